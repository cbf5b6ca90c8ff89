#include "footfall/logs/log_view.h"

namespace footfall::logs {

const IdlTypes& LogView::TypesOf(const Schema& schema) const {
  auto& slot = types_[schema.id];
  if (!slot) {
    try {
      slot = std::make_unique<IdlTypes>(schema.data);
    } catch (const IdlError& e) {
      types_.erase(schema.id);
      throw IdlError(log_.name() + ": schema " + std::to_string(schema.id) + " '" + schema.name + "': " + e.what());
    }
  }
  return *slot;
}

nlohmann::ordered_json LogView::Decode(const Message& m) const {
  const Channel& c = log_.channels().at(m.channel_id);
  const std::string where = log_.name() + ": topic '" + c.topic + "' message " + std::to_string(m.sequence);
  try {
    if (c.message_encoding == "json") return nlohmann::ordered_json::parse(m.data);
    const Schema* s = log_.SchemaOf(c);
    if (c.message_encoding != "cdr" || s == nullptr || s->encoding != "omgidl")
      throw IdlError("message encoding '" + c.message_encoding + "' with schema encoding '" +
                     (s ? s->encoding : std::string("none")) + "' is not decoded here (cdr + omgidl, or json)");
    return TypesOf(*s).Decode(s->name, m.data);
  } catch (const nlohmann::json::exception& e) {
    throw IdlError(where + ": " + e.what());
  } catch (const IdlError& e) {
    throw IdlError(where + ": " + e.what());
  }
}

void LogView::ForEach(const std::string& topic,
                      const std::function<void(const Message&, const nlohmann::ordered_json&)>& f) const {
  for (const auto& m : log_.messages())
    if (log_.channels().at(m.channel_id).topic == topic) f(m, Decode(m));
}

}  // namespace footfall::logs
