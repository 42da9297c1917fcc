// NewAsm at the console (manual 7.6, docs/console.md): the dialog of
// io/observer/teaching.hpp line by line, then the taught plan stored
// through the memory service (acknowledged once on disk, with an
// idempotency key), then the taught goal run.
#include <string>
#include <utility>

#include "actors/cli/console_internal.hpp"
#include "io/hubs/vocabulary_file.hpp"

namespace darwin::cli::console_detail {

namespace {

// Stores the finished dialog's episode, then runs its goal on line `d`.
void store_and_run(console_impl* self, line_done d) {
  auto& st = self->state;
  auto dialog = std::move(st.teaching);
  episode e;
  try {
    for (int n : neural::memory::encode(dialog->rows()))
      e.active.push_back(static_cast<uint16_t>(n));
  } catch (const std::exception& err) {
    return d.fail(std::string("the taught plan does not fit the sheet: ")
                  + err.what());
  }
  e.note = "taught: " + dialog->summary();
  e.key = st.ctx->node + "/console@" + std::to_string(st.incarnation)
          + "/taught " + std::to_string(++st.taught);
  const std::string verb = dialog->verb(), noun = dialog->noun();
  const auto rows = dialog->rows().size();
  with_service<svc::memory>(
    self, d, [self, d, e, verb, noun, rows](svc::memory::handle a) {
      self
        ->request(caf::actor_cast<memory_actor>(a),
                  self->state.ctx->request_timeout, store_atom::value, e)
        .then(
          [self, d, verb, noun, rows](uint32_t id) {
            d.write("memory:   stored the taught plan as episode "
                    + std::to_string(id) + " (" + std::to_string(rows)
                    + " rows); now " + verb + " " + noun + "\n");
            run_goal(self, verb, {noun}, d);
          },
          [d](caf::error& err) {
            d.fail("memory did not store the taught plan: " + describe(err));
          });
    });
}

} // namespace

void start_teaching(console_impl* self, line_done d) {
  auto& st = self->state;
  if (st.goal != 0)
    return d.fail("goal " + std::to_string(st.goal)
                  + " is still running here; teach when it has ended");
  try {
    st.teaching = std::make_unique<io::observer::teaching_dialog>(
      io::load_vocabulary(st.ctx->options<hubs_options>().vocabulary_path()));
  } catch (const std::exception& e) {
    return d.fail(std::string("NewAsm: ") + e.what());
  }
  d.write(st.teaching->prompt() + "\n");
  d.finish(true);
}

void teach_line(console_impl* self, const std::string& text, line_done d) {
  auto& st = self->state;
  const auto why = st.teaching->feed(text);
  if (!why.empty()) {
    d.write("error: " + why + "\n" + st.teaching->prompt() + "\n");
    return d.finish(false);
  }
  if (st.teaching->cancelled()) {
    st.teaching.reset();
    d.write("teaching cancelled: nothing taught\n");
    return d.finish(true);
  }
  if (st.teaching->finished()) {
    d.write("taught: " + st.teaching->summary() + "\n");
    return store_and_run(self, d);
  }
  d.write(st.teaching->prompt() + "\n");
  d.finish(true);
}

} // namespace darwin::cli::console_detail
