#include "map_labels.h"

#include <cmath>

namespace agglofit::app {

namespace {

struct Box {
  double left, right, bottom, top;
  bool Overlaps(const Box& o) const { return left < o.right && o.left < right && bottom < o.top && o.bottom < top; }
};

double ToPx(double v, double lo, double hi, double px) { return px * std::log(v / lo) / std::log(hi / lo); }
double FromPx(double p, double lo, double hi, double px) { return lo * std::exp(p / px * std::log(hi / lo)); }

}  // namespace

std::vector<PlacedLabel> PlaceLabels(const std::vector<LabelledPoint>& points, const LogLogView& v) {
  std::vector<Box> obstacles;
  for (const LabelledPoint& p : points) {
    const double px = ToPx(p.x, v.x_lo, v.x_hi, v.width_px), py = ToPx(p.y, v.y_lo, v.y_hi, v.height_px);
    obstacles.push_back({px - v.marker_px, px + v.marker_px, py - v.marker_px, py + v.marker_px});
  }
  std::vector<PlacedLabel> placed;
  for (const LabelledPoint& p : points) {
    const double px = ToPx(p.x, v.x_lo, v.x_hi, v.width_px), py = ToPx(p.y, v.y_lo, v.y_hi, v.height_px);
    const double w = v.char_width_px * static_cast<double>(p.text.size()), h = v.line_height_px, gap = v.marker_px + 2.0;
    // Candidate boxes by their left edge and bottom: right, left, above, below, then stacked.
    std::vector<std::pair<double, double>> candidates = {
        {px + gap, py - h / 2}, {px - gap - w, py - h / 2}, {px - w / 2, py + gap}, {px - w / 2, py - gap - h}};
    for (int k = 1; k <= 8; ++k) {
      candidates.push_back({px - w / 2, py + gap + k * h});
      candidates.push_back({px - w / 2, py - gap - (k + 1) * h});
    }
    Box chosen{candidates[0].first, candidates[0].first + w, candidates[0].second, candidates[0].second + h};
    for (const auto& [left, bottom] : candidates) {
      const Box b{left, left + w, bottom, bottom + h};
      if (b.left < 0 || b.right > v.width_px || b.bottom < 0 || b.top > v.height_px) continue;
      bool free = true;
      for (const Box& o : obstacles) free = free && !b.Overlaps(o);
      if (free) {
        chosen = b;
        break;
      }
    }
    obstacles.push_back(chosen);
    placed.push_back({chosen.left, chosen.right, chosen.bottom, chosen.top, FromPx(chosen.left, v.x_lo, v.x_hi, v.width_px),
                      FromPx(0.5 * (chosen.bottom + chosen.top), v.y_lo, v.y_hi, v.height_px)});
  }
  return placed;
}

}  // namespace agglofit::app
