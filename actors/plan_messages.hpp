#pragma once
/// @file
/// The one translation between the plan as memory and the observer hold it
/// (neural/memory/planner.hpp: plan_query, plan_result, plan_step) and as
/// it travels between them (messages: plan_request, plan). Pure functions.

#include "messages/messages.hpp"
#include "neural/memory/planner.hpp"

namespace darwin {

/// A plan request as it travels, and back.
plan_request request_of(const neural::memory::plan_query& q);
neural::memory::plan_query query_of(const plan_request& r);

/// A plan as it travels (the recalled sheets as episodes), and back (what
/// the observer needs: steps, reward, sources, why; cues and recalls are
/// counted, the candidates themselves stay in memory).
plan plan_of(const neural::memory::plan_result& r);
neural::memory::plan_result result_of(const plan& p);

} // namespace darwin
