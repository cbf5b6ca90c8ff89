// Fuzz target: the MCAP reader and the CDR decoder of stored IDL (logs/), which read log files a user
// was handed. Contract: McapReader returns (a file cut short is read up to its last complete record)
// or throws McapError; every message of a file it returns decodes to JSON or throws IdlError. Anything
// else (a crash, another exception, a hang on a length) is a bug. A file it returns, written again by
// McapWriter, reads back to the same messages.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "footfall/logs/log_view.h"
#include "footfall/logs/mcap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace footfall::logs;
  const McapReadLimits limits{.max_chunk_uncompressed = 64 << 20, .max_file_size = 64 << 20};
  std::optional<McapReader> reader;
  try {
    reader.emplace(std::string(reinterpret_cast<const char*>(data), size), "fuzz.mcap", limits);
  } catch (const McapError&) {
    return 0;
  }
  const LogView view(*reader);
  for (const auto& m : reader->messages()) {
    try {
      (void)view.Decode(m);
    } catch (const IdlError&) {
    }
  }
  // Written again: the same messages.
  const std::string copy = (std::filesystem::temp_directory_path() / ("footfall_mcap_fuzz_" + std::to_string(getpid()) + ".mcap")).string();
  {
    McapWriter w(copy);
    std::map<uint16_t, uint16_t> schemas, channels;
    for (const auto& [id, s] : reader->schemas()) schemas[id] = w.AddSchema(s.name, s.encoding, s.data);
    for (const auto& [id, c] : reader->channels()) channels[id] = w.AddChannel(c.schema_id ? schemas.at(c.schema_id) : 0, c.topic, c.message_encoding, c.metadata);
    for (const auto& m : reader->messages()) w.Write(channels.at(m.channel_id), m.log_time, m.publish_time, m.data);
    w.Close();
  }
  const McapReader again(copy, limits);
  std::filesystem::remove(copy);
  if (again.messages().size() != reader->messages().size()) std::abort();
  for (size_t i = 0; i < again.messages().size(); ++i)
    if (again.messages()[i].data != reader->messages()[i].data || again.messages()[i].log_time != reader->messages()[i].log_time) std::abort();
  return 0;
}
