#pragma once
// The error handling every logs tool's main shares: bad usage (std::invalid_argument) exits 2,
// anything else that fails (a bad file: McapError, IdlError, ...) exits `failure_code`; one line on
// stderr, "<tool>: error: <what>".
#include <cstdio>
#include <exception>
#include <stdexcept>

namespace footfall::logs {

template <class Body>
int RunTool(const char* tool, int failure_code, Body&& body) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
    return failure_code;
  }
}

}  // namespace footfall::logs
