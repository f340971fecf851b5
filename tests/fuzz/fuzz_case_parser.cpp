// libFuzzer target: any byte string as a case file must either parse into a validated case or be
// refused with schema::InputError; no crash, hang, leak or other exception.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "app/schema/case_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    granmix::CaseSpec spec = granmix::load_case_text(text, "fuzz.toml", "/nonexistent-fuzz-dir", {});
    if (spec.sweep) (void)granmix::sweep_points(*spec.sweep);
    (void)granmix::describe_plan(spec);
  } catch (const granmix::schema::InputError&) {
    // refused with a message: the expected outcome for bad input
  }
  return 0;
}
