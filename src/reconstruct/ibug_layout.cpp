#include "reconstruct/ibug_layout.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "ibug68_layout_data.h"

namespace facerig::reconstruct {

Eigen::RowVector3d TemplatePoint::on(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) const {
  Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
  for (int j = 0; j < 3; ++j) p += bary[j] * V.row(F(face, j));
  return p;
}

const IbugLayout& template_ibug68() {
  static const IbugLayout layout = [] {
    const auto j = nlohmann::json::parse(kIbug68LayoutJson);
    return ibug68_from_json(j.at("points"), "data/template/ibug68.json");
  }();
  return layout;
}

bool IbugContour::contains(int number) const {
  return std::find(right.begin(), right.end(), number) != right.end() ||
         std::find(left.begin(), left.end(), number) != left.end();
}

const IbugContour& template_contour() {
  static const IbugContour contour = [] {
    const auto j = nlohmann::json::parse(kIbug68LayoutJson).at("contour");
    IbugContour c;
    for (const char* side : {"right", "left"})
      for (const auto& n : j.at(side)) {
        const int k = n.get<int>();
        if (k < 1 || k > 68) throw Error("data/template/ibug68.json: contour point " + std::to_string(k) + " is not an iBUG number");
        (std::string(side) == "right" ? c.right : c.left).push_back(k);
      }
    return c;
  }();
  return contour;
}

IbugLayout locate_ibug68(const geometry::MeshQuery& template_surface, const Eigen::MatrixX3d& source_points) {
  if (source_points.rows() != 68) throw Error("iBUG layout: expected 68 points, got " + std::to_string(source_points.rows()));
  IbugLayout out;
  for (int k = 0; k < 68; ++k) {
    if (!source_points.row(k).allFinite()) continue;
    const auto sp = template_surface.closest_point(source_points.row(k).transpose());
    if (!sp) throw Error("iBUG layout: point " + std::to_string(k + 1) + " finds no closest point on the template");
    out[std::size_t(k)] = TemplatePoint{sp->face, sp->bary};
  }
  return out;
}

IbugLayout completed(const IbugLayout& layout) {
  IbugLayout out = layout;
  for (std::size_t k = 0; k < 68; ++k)
    if (!out[k]) out[k] = template_ibug68()[k];
  return out;
}

nlohmann::json ibug68_to_json(const IbugLayout& layout) {
  // Keyed by iBUG number, the missing ones left out (glTF extras cannot hold nulls).
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < 68; ++k) {
    const auto& p = layout[k];
    if (!p) continue;
    auto r7 = [](double x) { return std::round(x * 1e7) / 1e7; };
    j[std::to_string(k + 1)] = {{"face", p->face}, {"bary", {r7(p->bary[0]), r7(p->bary[1]), r7(p->bary[2])}}};
  }
  return j;
}

IbugLayout ibug68_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": the iBUG layout must be an object keyed by iBUG number (\"1\" .. \"68\")");
  IbugLayout out;
  for (const auto& [key, e] : j.items()) {
    int k = 0;
    try {
      k = std::stoi(key);
    } catch (const std::exception&) {
      k = 0;
    }
    if (k < 1 || k > 68) throw Error(source + ": '" + key + "' is not an iBUG number 1..68");
    if (!e.is_object() || !e.contains("face") || !e.contains("bary") || !e["bary"].is_array() || e["bary"].size() != 3)
      throw Error(source + ": iBUG point " + key + " needs \"face\" and three \"bary\" weights");
    TemplatePoint p;
    p.face = e["face"].get<int>();
    for (int i = 0; i < 3; ++i) p.bary[i] = e["bary"][std::size_t(i)].get<double>();
    if (p.face < 0 || !p.bary.allFinite()) throw Error(source + ": iBUG point " + key + " is not a valid surface point");
    out[std::size_t(k - 1)] = p;
  }
  return out;
}

}  // namespace facerig::reconstruct
