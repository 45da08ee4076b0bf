#include "rig/average.h"

#include <map>

#include "align/generalised_procrustes.h"
#include "core/error.h"

namespace facerig::rig {

AverageResult average_rigs(const std::vector<Rig>& rigs, const std::vector<std::string>& names) {
  if (rigs.empty()) throw Error("average: no rigs given");
  if (names.size() != rigs.size()) throw Error("average: one name per rig is needed");
  const Eigen::Index n = rigs.front().neutral.V.rows();
  std::vector<Eigen::MatrixXd> P(rigs.size());
  std::vector<std::vector<MorphTarget>> shapes(rigs.size());
  for (std::size_t i = 0; i < rigs.size(); ++i) {
    const Rig& r = rigs[i];
    if (r.neutral.V.rows() != n || r.neutral.F.rows() != rigs.front().neutral.F.rows())
      throw Error("average: " + names[i] + " has " + std::to_string(r.neutral.V.rows()) + " vertices, " +
                  names.front() + " " + std::to_string(n) + ": rigs must share the template topology");
    // Everything in mm, whatever units each rig came in.
    const double to_mm = r.neutral.units.empty() ? 1.0 : metres_per_unit(r.neutral.units) * 1000.0;
    P[i] = r.neutral.V * to_mm;
    for (const auto& s : r.shapes) shapes[i].push_back({s.name, s.D * to_mm});
  }
  // Generalised Procrustes with scale: every person at the mean size, in the first's frame.
  const align::GeneralisedProcrustes gpa = align::generalised_procrustes(P, /*with_scale=*/true);
  const std::vector<align::RigidTransform>& T = gpa.transforms;
  const Eigen::MatrixXd& mean = gpa.mean;

  AverageResult out;
  out.rig.neutral = rigs.front().neutral;
  out.rig.neutral.V = mean;
  out.rig.neutral.units = "mm";
  out.rig.neutral.targets.clear();
  out.report["people"] = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < rigs.size(); ++i)
    out.report["people"][names[i]] = {{"scale", T[i].scale},
                                      {"rotation_deg", T[i].rotation_degrees()},
                                      {"neutral_to_mean_rms_mm",
                                       std::sqrt((T[i].apply(P[i]) - mean).rowwise().squaredNorm().mean())}};
  // Shapes in first-seen order; a displacement turns with R and grows with the scale.
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<std::size_t, Eigen::MatrixXd>>> by_name;
  for (std::size_t i = 0; i < rigs.size(); ++i)
    for (const auto& s : shapes[i]) {
      if (!by_name.count(s.name)) order.push_back(s.name);
      by_name[s.name].emplace_back(i, T[i].scale * s.D * T[i].R.transpose());
    }
  if (order.empty()) throw Error("average: the rigs have no shapes");
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& name : order) {
    const auto& each = by_name[name];
    Eigen::MatrixXd avg = Eigen::MatrixXd::Zero(n, 3);
    for (const auto& [i, D] : each) avg += D / double(each.size());
    out.rig.shapes.push_back({name, avg});
    nlohmann::ordered_json j;
    const double size = avg.rowwise().norm().mean();
    j["people"] = each.size();
    j["average_displacement_mean_mm"] = size;
    // How far a single-person base is from the average one, shape by shape.
    for (const auto& [i, D] : each) {
      const Eigen::VectorXd d = (D - avg).rowwise().norm();
      j["difference_from_average"][names[i]] = {{"mean_mm", d.mean()}, {"max_mm", d.maxCoeff()},
                                                {"relative", size > 0 ? d.mean() / size : 0.0}};
      sources[name].push_back(names[i]);
    }
    out.report["shapes"][name] = j;
  }
  out.rig.metadata = {{"convention", "facerig-48"}, {"average_of", names}, {"units", "mm"},
                      {"texture_from", names.front()}, {"shape_sources", sources}};
  return out;
}

}  // namespace facerig::rig
