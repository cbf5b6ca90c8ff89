// Fuzz target: the problem-file parser (transcription/problem_file.h), the text every request
// carries. Contract: ParseProblem returns or throws ProblemError naming the field; anything else
// (another exception, a crash, a sanitizer report) is a bug.
#include <cstdint>
#include <string>

#include "footfall/cito/transcription/problem_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)footfall::cito::ParseProblem(text, "fuzz");
  } catch (const footfall::cito::ProblemError&) {
  }
  return 0;
}
