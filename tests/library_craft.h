#pragma once
// Crafting library files for tests: rewrites a footfall trajectory library's JSON body and gives
// it a valid header (entry count, checksum), as a hostile user with a text editor could.
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "footfall/warmstart/trajectory_library.h"

namespace footfall::testing_support {

inline void RewriteLibrary(const std::string& path, const std::function<void(nlohmann::json& body)>& edit) {
  std::ifstream in(path, std::ios::binary);
  std::string header;
  std::getline(in, header);
  std::stringstream rest;
  rest << in.rdbuf();
  nlohmann::json body = nlohmann::json::parse(rest.str());
  edit(body);
  const std::string text = body.dump();
  char tag[64] = {0};
  int version = 0;
  std::sscanf(header.c_str(), "%63s %d", tag, &version);
  char line[160];
  std::snprintf(line, sizeof line, "%s %d %zu %llx", tag, version, body.at("entries").size(),
                static_cast<unsigned long long>(warmstart::LibraryChecksum(text)));
  std::ofstream(path, std::ios::binary | std::ios::trunc) << line << "\n" << text << "\n";
}

}  // namespace footfall::testing_support
