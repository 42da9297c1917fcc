#pragma once
/// @file
/// The one type-ID block of darwin: every atom, struct, error enum and typed
/// handle that travels between actors. Debian's CAF is built without type-ID
/// checks, so a type missing here compiles and then arrives EMPTY at a remote
/// peer: tests/messages round-trips every entry of this block.

#include <caf/type_id.hpp>

#include "messages/interfaces.hpp"
#include "messages/messages.hpp"

CAF_BEGIN_TYPE_ID_BLOCK(darwin, caf::first_custom_type_id)

CAF_ADD_TYPE_ID(darwin, (darwin::vec3))
CAF_ADD_TYPE_ID(darwin, (darwin::pose6d))
CAF_ADD_TYPE_ID(darwin, (darwin::user_goal))
CAF_ADD_TYPE_ID(darwin, (darwin::goal_accepted))
CAF_ADD_TYPE_ID(darwin, (darwin::progress_kind))
CAF_ADD_TYPE_ID(darwin, (darwin::prompt_kind))
CAF_ADD_TYPE_ID(darwin, (darwin::goal_progress))
CAF_ADD_TYPE_ID(darwin, (darwin::answer_kind))
CAF_ADD_TYPE_ID(darwin, (darwin::user_answer))
CAF_ADD_TYPE_ID(darwin, (darwin::word_code))
CAF_ADD_TYPE_ID(darwin, (darwin::hub_kind))
CAF_ADD_TYPE_ID(darwin, (darwin::hub_activation))
CAF_ADD_TYPE_ID(darwin, (darwin::episode))
CAF_ADD_TYPE_ID(darwin, (darwin::plan_step))
CAF_ADD_TYPE_ID(darwin, (darwin::plan))
CAF_ADD_TYPE_ID(darwin, (darwin::plan_request))
CAF_ADD_TYPE_ID(darwin, (darwin::memory_stats))
CAF_ADD_TYPE_ID(darwin, (darwin::pmp_goal))
CAF_ADD_TYPE_ID(darwin, (darwin::joint_point))
CAF_ADD_TYPE_ID(darwin, (darwin::joint_trajectory))
CAF_ADD_TYPE_ID(darwin, (darwin::pmp_request))
CAF_ADD_TYPE_ID(darwin, (darwin::pmp_reply))
CAF_ADD_TYPE_ID(darwin, (darwin::joint_state))
CAF_ADD_TYPE_ID(darwin, (darwin::gripper_action))
CAF_ADD_TYPE_ID(darwin, (darwin::gripper_command))
CAF_ADD_TYPE_ID(darwin, (darwin::gripper_state))
CAF_ADD_TYPE_ID(darwin, (darwin::camera_frame_info))
CAF_ADD_TYPE_ID(darwin, (darwin::detection_2d))
CAF_ADD_TYPE_ID(darwin, (std::vector<darwin::detection_2d>))
CAF_ADD_TYPE_ID(darwin, (darwin::object_pose))
CAF_ADD_TYPE_ID(darwin, (darwin::scene))
CAF_ADD_TYPE_ID(darwin, (darwin::service_info))
CAF_ADD_TYPE_ID(darwin, (darwin::child_report))
CAF_ADD_TYPE_ID(darwin, (darwin::node_report))
CAF_ADD_TYPE_ID(darwin, (darwin::trace_record))
CAF_ADD_TYPE_ID(darwin, (darwin::trace_batch))
CAF_ADD_TYPE_ID(darwin, (darwin::directory_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::supervisor_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::hubs_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::memory_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::pmp_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::robot_io_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::grasp_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::align_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::vision_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::opc_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::hub_code))
CAF_ADD_TYPE_ID(darwin, (darwin::rgbd_image))
CAF_ADD_TYPE_ID(darwin, (darwin::world_actor))
CAF_ADD_TYPE_ID(darwin, (darwin::observer_actor))
CAF_ADD_TYPE_ID(darwin, (std::vector<darwin::object_pose>))
CAF_ADD_TYPE_ID(darwin, (darwin::release_report))
CAF_ADD_TYPE_ID(darwin, (darwin::align_report))
CAF_ADD_TYPE_ID(darwin, (darwin::peer_hello))
CAF_ADD_TYPE_ID(darwin, (darwin::peer_status))
CAF_ADD_TYPE_ID(darwin, (std::vector<darwin::peer_status>))
CAF_ADD_TYPE_ID(darwin, (darwin::held_query))

CAF_END_TYPE_ID_BLOCK(darwin)
