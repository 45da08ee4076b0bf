// Fast, exact number text: shortest round-trip formatting and strict parsing.
#pragma once
#include <charconv>
#include <string>
#include <string_view>

namespace facerig {

/// Appends the shortest text that reads back as exactly `value`.
inline void append_number(std::string& out, double value) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? end : buf);
}
inline void append_number(std::string& out, long long value) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, ec == std::errc() ? end : buf);
}
inline void append_number(std::string& out, int value) { append_number(out, (long long)value); }

/// Parses all of `text` as a number; false on any trailing or missing characters.
template <class T>
bool parse_number(std::string_view text, T& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

}  // namespace facerig
