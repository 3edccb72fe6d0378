#include "cli/judgement_text.h"

#include <fmt/format.h>

namespace flowarrest::cli {

std::vector<std::string> printed_observables() { return {"phi", "mu", "p", "tau", "Z", "ac", "gdot", "I"}; }

std::string judgement_text(const Judgement& j, double tc, const std::vector<std::string>& observables) {
  const SteadyState& st = j.steady;
  std::string text = fmt::format("outcome: {}", to_string(j.outcome));
  if (j.outcome == Outcome::kArrest) text += fmt::format(" at t = {:.6g} t_c", j.arrest_time / tc);
  text += fmt::format("\n  steady state over t = {:.6g} .. {:.6g} t_c ({} samples, {} blocks):\n",
                      st.t_from / tc, st.t_to / tc, st.samples, st.blocks);
  for (const std::string& name : observables) {
    const MeanWithError& m = st[name];
    text += fmt::format("    {:<4} = {:.6g} +- {:.2g}\n", name, m.mean, m.error);
  }
  return text;
}

}  // namespace flowarrest::cli
