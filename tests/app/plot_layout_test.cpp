// The layout of two pictures: the names on mode_map.png do not overlap each other or any point, and
// compaction.png's three branches are told apart by the piston's speed.
#include <cmath>
#include <string>
#include <vector>

#include "die_branches.h"
#include "map_labels.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using app::LabelledPoint;
using app::LogLogView;
using app::PlacedLabel;

LogLogView MapView() {
  LogLogView v;
  v.x_lo = 0.002, v.x_hi = 1.0, v.y_lo = 0.005, v.y_hi = 3.0;
  v.width_px = 783, v.height_px = 486;
  v.char_width_px = 6.5, v.line_height_px = 13, v.marker_px = 7;
  return v;
}

bool Overlap(const PlacedLabel& a, const PlacedLabel& b) {
  return a.left < b.right && b.left < a.right && a.bottom < b.top && b.bottom < a.top;
}

double Px(double v, double lo, double hi, double px) { return px * std::log(v / lo) / std::log(hi / lo); }

void ExpectClearLayout(const std::vector<LabelledPoint>& points, const LogLogView& v) {
  const std::vector<PlacedLabel> labels = app::PlaceLabels(points, v);
  ASSERT_EQ(labels.size(), points.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const PlacedLabel& l = labels[i];
    EXPECT_NEAR(l.right - l.left, v.char_width_px * static_cast<double>(points[i].text.size()), 1e-9);
    EXPECT_GE(l.left, 0.0) << points[i].text;
    EXPECT_LE(l.right, v.width_px) << points[i].text;
    EXPECT_GE(l.bottom, 0.0) << points[i].text;
    EXPECT_LE(l.top, v.height_px) << points[i].text;
    // The data coordinates name the same place as the box (left edge, vertical middle).
    EXPECT_NEAR(Px(l.x, v.x_lo, v.x_hi, v.width_px), l.left, 1e-6);
    EXPECT_NEAR(Px(l.y, v.y_lo, v.y_hi, v.height_px), 0.5 * (l.bottom + l.top), 1e-6);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_FALSE(Overlap(l, labels[j])) << points[i].text << " on " << points[j].text;
    for (const LabelledPoint& p : points) {
      const double px = Px(p.x, v.x_lo, v.x_hi, v.width_px), py = Px(p.y, v.y_lo, v.y_hi, v.height_px);
      const PlacedLabel marker{px - v.marker_px, px + v.marker_px, py - v.marker_px, py + v.marker_px, 0, 0};
      EXPECT_FALSE(Overlap(l, marker)) << points[i].text << " on the point of " << p.text;
    }
  }
}

// The paper's six variants (Sec. 4.1.6, Fig. 9; data/paper_facts.json) at sigma_c/E_b and E_b/E with
// E = 2.5 GPa: sugar and gluten share E_b = 500, sigma_c = 8 MPa.
TEST(MapLabels, ThePapersSixVariantsGetNamesThatOverlapNothing) {
  const double E = 2500;
  const std::vector<LabelledPoint> points = {
      {"PS", 11.0 / 250, 250 / E},           {"PS steamed", 7.5 / 250, 250 / E},
      {"PS + 5% sugar", 8.0 / 500, 500 / E}, {"PS + 5% sugar, steamed", 18.0 / 400, 400 / E},
      {"PS + 5% gluten", 8.0 / 500, 500 / E}, {"PS + 5% gluten, steamed", 8.0 / 25, 25 / E},
      {"material (fit)", 13.8 / 309.5, 309.5 / E}};
  ExpectClearLayout(points, MapView());
}

TEST(MapLabels, PointsOnOnePlaceGetStackedNames) {
  ExpectClearLayout({{"one", 0.05, 0.1}, {"two", 0.05, 0.1}, {"three", 0.05, 0.1}, {"four", 0.05, 0.1}}, MapView());
}

protocol::CompactionRow Row(protocol::Stage stage, double time, double z) { return {stage, 0, time, z, 1e6, 0.5, 1.0}; }

// Rows 1 ms apart: five at 1e-2 m/s from row 0, one reached at 7e-3 m/s (the speed changed inside
// the interval), four at 1e-3 m/s, then three unloading rows.
TEST(DieBranches, TheApproachEndsWhereThePistonSlowsDown) {
  using protocol::Stage;
  std::vector<protocol::CompactionRow> rows;
  double t = 0, z = 1e-3;
  rows.push_back(Row(Stage::kCompaction, t, z));
  for (double v : {1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 7e-3, 1e-3, 1e-3, 1e-3, 1e-3}) rows.push_back(Row(Stage::kCompaction, t += 1e-3, z -= v * 1e-3));
  for (int k = 0; k < 3; ++k) rows.push_back(Row(Stage::kUnloading, t += 1e-3, z += 1e-6));
  const app::DieBranches b = app::SplitDieBranches(rows, 1e-2, 1e-3);
  EXPECT_EQ(b.approach_end, 6u);     // 7e-3 lies above sqrt(1e-2 * 1e-3) = 3.2e-3
  EXPECT_EQ(b.compaction_end, 10u);  // the last compaction row

  // One piston speed throughout: no approach branch.
  const app::DieBranches same = app::SplitDieBranches(rows, 1e-3, 1e-3);
  EXPECT_EQ(same.approach_end, 0u);
  EXPECT_EQ(same.compaction_end, 10u);
}

}  // namespace
}  // namespace agglofit::testing
