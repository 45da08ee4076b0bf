#include "render/sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "caricature/caricature.h"
#include "render/canvas.h"

namespace facerig::render {

SheetKind parse_sheet(const std::string& text) {
  if (text == "expressions") return SheetKind::expressions;
  if (text == "heatmap") return SheetKind::heatmap;
  if (text == "vectors") return SheetKind::vectors;
  if (text == "shapes") return SheetKind::shapes;
  throw Error("unknown sheet \"" + text + "\": use expressions, heatmap, vectors or shapes");
}

namespace {

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::vector<const MorphTarget*> chosen_shapes(const rig::Rig& rig, const SheetOptions& o) {
  std::vector<const MorphTarget*> out;
  if (o.shapes.empty())
    for (const auto& s : rig.shapes) out.push_back(&s);
  for (const auto& name : o.shapes) {
    const MorphTarget* s = rig.find(name);
    if (!s) {
      std::string have;
      for (const auto& t : rig.shapes) have += (have.empty() ? "" : ", ") + t.name;
      throw Error("sheet: the rig has no shape \"" + name + "\" (it has: " + (have.empty() ? "none" : have) + ")");
    }
    out.push_back(s);
  }
  if (out.empty()) throw Error("sheet: the rig has no shapes to show");
  return out;
}

// A box around the neutral and every shape at full weight, so no cell crops a face.
Eigen::Matrix<double, 2, 3> sheet_box(const rig::Rig& rig, const std::vector<const MorphTarget*>& shapes) {
  Eigen::Matrix<double, 2, 3> b = bounds(rig.neutral.V);
  for (const auto* s : shapes) {
    const auto e = bounds(rig.neutral.V + s->D);
    b.row(0) = b.row(0).cwiseMin(e.row(0));
    b.row(1) = b.row(1).cwiseMax(e.row(1));
  }
  return b;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = std::size_t(std::clamp(q, 0.0, 1.0) * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

constexpr Rgb kInk{30, 30, 30};

}  // namespace

Image figure_sheet(const rig::Rig& rig, SheetKind kind, const SheetOptions& o) {
  const auto shapes = chosen_shapes(rig, o);
  const int cw = o.cell_width, ch = o.cell_height;
  if (cw < 16 || ch < 16 || cw > 4096 || ch > 4096) throw Error("sheet: cells must be 16 to 4096 pixels a side");
  const std::string units = rig.neutral.units.empty() ? "units" : rig.neutral.units;
  Renderer r(cw, ch);
  r.set_mesh(rig.neutral);
  const Camera cam = frame_camera(sheet_box(rig, shapes), o.view, double(cw) / double(ch));
  const float label = std::max(12.0f, float(ch) * 0.07f);
  const int pad = int(label * 0.6f);
  const int title_h = int(label * 1.8f);

  if (kind == SheetKind::expressions) {
    if (o.steps.empty()) throw Error("sheet: no steps to show");
    const int left = pad + [&] {
      int w = 0;
      for (const auto* s : shapes) w = std::max(w, text_width(s->name, label));
      return w;
    }() + pad;
    const int head = title_h + int(label * 1.6f);
    const int W = left + cw * int(o.steps.size()) + pad, H = head + ch * int(shapes.size()) + pad;
    Image sheet = blank_image(W, H);
    draw_text(sheet, pad, int(label * 1.3f), o.title.empty() ? "Expressions at increasing weight (P0 + t M)" : o.title,
              label, kInk);
    for (std::size_t j = 0; j < o.steps.size(); ++j) {
      const std::string t = format("%.0f %%", o.steps[j] * 100);
      draw_text(sheet, left + int(j) * cw + (cw - text_width(t, label)) / 2, head - int(label * 0.4f), t, label, kInk);
    }
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      const int y = head + int(i) * ch;
      draw_text(sheet, pad, y + ch / 2 + int(label / 3), shapes[i]->name, label, kInk);
      for (std::size_t j = 0; j < o.steps.size(); ++j)
        paste(sheet, r.draw(cam, rig.neutral.V + o.steps[j] * shapes[i]->D), left + int(j) * cw, y);
    }
    return sheet;
  }

  // heatmap and vectors: a grid of cells, one per shape, labelled below.
  const int cols = std::min<int>(int(shapes.size()), shapes.size() <= 4 ? int(shapes.size()) : 3 + (shapes.size() > 9));
  const int rows = (int(shapes.size()) + cols - 1) / cols;
  const int label_h = int(label * 1.6f);
  const int bar_h = kind == SheetKind::heatmap ? int(label * 5.0f) : 0;
  const int W = pad + cols * cw + pad, H = title_h + rows * (ch + label_h) + bar_h + pad;
  Image sheet = blank_image(W, H);
  double top = 0;
  if (kind == SheetKind::heatmap) {
    for (const auto* s : shapes) top = std::max(top, percentile(std::vector<double>(s->D.rowwise().norm().begin(),
                                                                                    s->D.rowwise().norm().end()),
                                                                0.99));
    if (!(top > 0)) top = 1;
  }
  draw_text(sheet, pad, int(label * 1.3f),
            o.title.empty() ? (kind == SheetKind::heatmap  ? "Displacement magnitude |M| per expression"
                               : kind == SheetKind::shapes ? std::string("Every shape at full weight")
                                                           : "Displacement vectors from the neutral" +
                                                                (o.vector_scale != 1 ? format(" (x%.3g)", o.vector_scale) : std::string()))
                            : o.title,
            label, kInk);
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const int x = pad + int(i) % cols * cw, y = title_h + int(i) / cols * (ch + label_h);
    const MorphTarget& s = *shapes[i];
    Image cell;
    if (kind == SheetKind::heatmap) {
      DrawOptions d;
      d.colours.resize(s.D.rows(), 3);
      for (Eigen::Index v = 0; v < s.D.rows(); ++v) d.colours.row(v) = colormap(s.D.row(v).norm() / top).transpose();
      cell = r.draw(cam, {}, d);
    } else if (kind == SheetKind::shapes) {
      cell = r.draw(cam, rig.neutral.V + s.D);
    } else {
      // The vertices of the second subdivision level (the template's ids are kept by every
      // split): evenly spread over the face.
      const Eigen::Index n = std::min<Eigen::Index>(s.D.rows(), 2456);
      Segments seg;
      seg.A = rig.neutral.V.topRows(n);
      seg.B = seg.A + o.vector_scale * s.D.topRows(n);
      DrawOptions d;
      d.colours = Eigen::MatrixXd::Constant(s.D.rows(), 3, 0.82);
      cell = r.draw(cam, {}, d, &seg);
    }
    paste(sheet, cell, x, y);
    // In mm whatever the rig's units (a rig in metres printed "max 0.0 m").
    const double biggest = s.D.rowwise().norm().maxCoeff();
    const std::string name = s.name + (rig.neutral.units.empty()
                                           ? format("  (max %.1f units)", biggest)
                                           : format("  (max %.1f mm)", biggest * metres_per_unit(units) * 1000));
    draw_text(sheet, x + (cw - text_width(name, label * 0.8f)) / 2, y + ch + int(label * 1.1f), name, label * 0.8f, kInk);
  }
  if (kind == SheetKind::heatmap) {
    // The scale bar: the colour map from 0 to `top`, ticks in the rig's units.
    const int bx = pad + int(label), bw = W - 2 * bx, by = H - pad - bar_h + int(label * 1.6f), bh = int(label * 1.1f);
    for (int xx = 0; xx < bw; ++xx) {
      const Eigen::Vector3d c = colormap(double(xx) / double(std::max(1, bw - 1)));
      fill_rect(sheet, bx + xx, by, 1, bh,
                {std::uint8_t(std::lround(c.x() * 255)), std::uint8_t(std::lround(c.y() * 255)),
                 std::uint8_t(std::lround(c.z() * 255))});
    }
    const double step = std::pow(10.0, std::floor(std::log10(top / 4)));
    const double tick = top / step > 20 ? 5 * step : top / step > 8 ? 2 * step : step;
    for (double v = 0; v <= top * 1.0001; v += tick) {
      const int tx = bx + int(std::lround(v / top * (bw - 1)));
      fill_rect(sheet, tx, by + bh, 1, int(label * 0.4f), kInk);
      const std::string t = format(tick < 1 ? "%.1f" : "%.0f", v);
      draw_text(sheet, tx - text_width(t, label * 0.8f) / 2, by + bh + int(label * 1.3f), t, label * 0.8f, kInk);
    }
    const std::string u = "|M| in " + units + " (colours saturate at the largest 99th percentile, " +
                          format("%.1f", top) + ")";
    draw_text(sheet, bx, by - int(label * 0.25f), u, label * 0.75f, kInk);
  }
  return sheet;
}

Image caricature_sheet(const Mesh& face, const Mesh& average, const std::vector<double>& factors, bool with_scale,
                       bool pca, const SheetOptions& o) {
  if (factors.empty()) throw Error("sheet: no factors to show");
  const int cw = o.cell_width, ch = o.cell_height;
  if (cw < 16 || ch < 16 || cw > 4096 || ch > 4096) throw Error("sheet: cells must be 16 to 4096 pixels a side");
  std::vector<std::vector<Eigen::MatrixXd>> rows;
  std::vector<std::string> row_names;
  for (int r = 0; r < (pca ? 2 : 1); ++r) {
    caricature::CaricatureOptions co;
    co.with_scale = with_scale;
    co.pca = r == 1;
    rows.emplace_back();
    for (double f : factors) {
      co.factor = f;
      rows.back().push_back(caricature::caricature(face, average, co));
    }
    row_names.push_back(r == 0 ? "vertices" : "components");
  }
  Eigen::Matrix<double, 2, 3> box = bounds(face.V);
  for (const auto& row : rows)
    for (const auto& V : row) {
      const auto b = bounds(V);
      box.row(0) = box.row(0).cwiseMin(b.row(0));
      box.row(1) = box.row(1).cwiseMax(b.row(1));
    }
  Renderer r(cw, ch);
  r.set_mesh(face);
  const Camera cam = frame_camera(box, o.view, double(cw) / double(ch));
  const float label = std::max(12.0f, float(ch) * 0.07f);
  const int pad = int(label * 0.6f), title_h = int(label * 1.8f), head = title_h + int(label * 2.6f);
  const int left = pca ? pad + text_width("components", label) + pad : pad;
  const int W = left + cw * int(factors.size()) + pad, H = head + ch * int(rows.size()) + pad;
  Image sheet = blank_image(W, H);
  draw_text(sheet, pad, int(label * 1.3f), o.title.empty() ? "Anti-caricature, original and caricature" : o.title, label, kInk);
  for (std::size_t j = 0; j < factors.size(); ++j) {
    const std::string kind = factors[j] < 1 ? "anti-caricature" : factors[j] > 1 ? "caricature" : "original";
    const std::string f = format("F = %.2g", factors[j]);
    const int x = left + int(j) * cw;
    draw_text(sheet, x + (cw - text_width(kind, label)) / 2, head - int(label * 1.5f), kind, label, kInk);
    draw_text(sheet, x + (cw - text_width(f, label * 0.8f)) / 2, head - int(label * 0.4f), f, label * 0.8f, kInk);
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (pca) draw_text(sheet, pad, head + int(i) * ch + ch / 2, row_names[i], label, kInk);
    for (std::size_t j = 0; j < factors.size(); ++j) paste(sheet, r.draw(cam, rows[i][j]), left + int(j) * cw, head + int(i) * ch);
  }
  return sheet;
}

}  // namespace facerig::render
