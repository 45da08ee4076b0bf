#include "landmarks/pts.h"

#include <cmath>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace facerig::landmarks {

Points2D parse_pts(std::string_view text, const std::string& source) {
  std::vector<std::string_view> tokens;
  for (std::size_t i = 0; i < text.size();) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (j > i) tokens.push_back(text.substr(i, j - i));
    i = j;
  }
  std::size_t t = 0;
  long long declared = -1;
  // Header: "key: value" pairs until "{".
  while (t < tokens.size() && tokens[t] != "{") {
    if (tokens[t] == "n_points:" && t + 1 < tokens.size()) {
      if (!parse_number(tokens[t + 1], declared) || declared < 0)
        throw Error(source + ": n_points is not a count");
      ++t;
    }
    ++t;
  }
  if (t >= tokens.size()) throw Error(source + ": no '{' opening the points (not a .pts file?)");
  if (declared < 0) throw Error(source + ": no n_points line");
  ++t;
  std::vector<double> values;
  bool closed = false;
  for (; t < tokens.size(); ++t) {
    if (tokens[t] == "}") {
      closed = true;
      break;
    }
    double v = 0;
    if (!parse_number(tokens[t], v) || !std::isfinite(v))
      throw Error(source + ": '" + std::string(tokens[t].substr(0, 20)) + "' is not a finite coordinate");
    values.push_back(v);
  }
  if (!closed) throw Error(source + ": no '}' closing the points (truncated?)");
  if (values.size() % 2) throw Error(source + ": odd number of coordinates");
  const auto n = static_cast<long long>(values.size() / 2);
  if (n != declared)
    throw Error(source + ": n_points says " + std::to_string(declared) + " but " + std::to_string(n) +
                " points follow");
  if (n != 68 && n != 51)
    throw Error(source + ": " + std::to_string(n) + " points; only 68 (iBUG-68) or 51 (iBUG 18..68) are read");
  Points2D out;
  out.P.resize(n, 2);
  for (long long i = 0; i < n; ++i) out.P.row(i) << values[2 * i], values[2 * i + 1];
  const int first = n == 68 ? 1 : 18;
  for (int i = 0; i < n; ++i) out.ibug.push_back(first + i);
  return out;
}

Points2D read_pts(const std::filesystem::path& path) { return parse_pts(read_file(path), path.string()); }

}  // namespace facerig::landmarks
