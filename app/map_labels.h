#pragma once
// Where mode_map.png writes the name of each point so that no two names, and no name and a point,
// overlap (two of the paper's variants share E_b = 500 and sigma_c = 8 MPa). Each label is tried
// to the right of its point, left of it, above, below, and then stacked further above and below,
// on an estimate of the picture's pixels; the first free place wins.
#include <string>
#include <vector>

namespace agglofit::app {

// The plot area of a log-log picture, and the size of a label's characters, in pixels.
struct LogLogView {
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;  // the axes' ranges (positive)
  double width_px = 0, height_px = 0;             // the plot area
  double char_width_px = 0, line_height_px = 0;   // the label font
  double marker_px = 0;                           // half the side of a point's marker
};

struct LabelledPoint {
  std::string text;
  double x = 0, y = 0;  // data coordinates
};

// A label's box in pixels of the plot area (x right, y up) and its place in data coordinates:
// the middle of its left edge (gnuplot: `set label ... at x, y left`).
struct PlacedLabel {
  double left = 0, right = 0, bottom = 0, top = 0;  // [px]
  double x = 0, y = 0;                             // data coordinates
};

// One label per point, in the same order; every point's marker is an obstacle to every label.
std::vector<PlacedLabel> PlaceLabels(const std::vector<LabelledPoint>& points, const LogLogView& view);

}  // namespace agglofit::app
