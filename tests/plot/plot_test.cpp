// The plotting module: every figure is a valid SVG whose axis titles are real
// <text>, plus a PDF and a 2x PNG; figures without labels are refused; the
// HTML helpers, ticks, label placement and provenance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>


#include "plm/version.h"
#include "png_image.h"
#include "plot/figure.h"
#include "plot/html.h"
#include "plot/label_placement.h"
#include "plot/motion_map_figure.h"
#include "plot/provenance.h"
#include "plot/svg_check.h"
#include "plot/ticks.h"

namespace fs = std::filesystem;
using namespace plm::plot;

namespace {

std::string temp_stem(const std::string& name) { return (fs::path(::testing::TempDir()) / ("plm_plot_" + name)).string(); }

Chart labelled_scatter() {
  Chart c;
  c.title = "A scatter";
  c.x = {.label = "time", .unit = "s"};
  c.y = {.label = "count"};
  c.points.push_back({.x = {0, 1, 2}, .y = {3, 1, 2}, .labels = {"a", "b", "c"}, .legend = "points"});
  return c;
}

Chart grid_chart() {
  Chart c;
  c.title = "A grid";
  c.x = {.label = "column", .categories = {"A", "B", "C"}};
  c.y = {.label = "row", .categories = {"A", "B", "C"}, .reversed = true};
  c.grid = CellGrid{3, 3, {0, 0.5, 1, 0.5, 0, NAN, 1, NAN, 0}, 0, 1};
  c.colour_bar = ColourBar{"difference", ""};
  return c;
}

TEST(Figure, RefusesAFigureWithoutTitleOrAxisLabels) {
  Chart c = labelled_scatter();
  EXPECT_TRUE(render(c).ok());
  c.x.label.clear();
  auto r = render(c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("x axis label"), std::string::npos) << r.error().message;
  c = labelled_scatter();
  c.y.label.clear();
  EXPECT_FALSE(render(c).ok());
  c = labelled_scatter();
  c.title.clear();
  EXPECT_FALSE(render(c).ok());
  Chart g = grid_chart();
  g.colour_bar.reset();  // colour carries a value: a colour bar is required
  EXPECT_FALSE(render(g).ok());
}

TEST(Figure, WritesSvgPdfAndPngWithRealText) {
  const std::string stem = temp_stem("scatter");
  auto f = write_figure(labelled_scatter(), stem);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  for (const char* ext : {".svg", ".pdf", ".png"}) EXPECT_GT(fs::file_size(stem + ext), 200u) << ext;
  EXPECT_EQ(f->pdf.substr(0, 5), "%PDF-");
  EXPECT_EQ(f->png.substr(1, 3), "PNG");
  const auto png = plm_test::load_png(stem + ".png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.w, static_cast<int>(std::ceil(f->width * 2)));  // 2 pixels per point
  const auto texts = plm::testing::svg_texts(stem + ".svg");
  ASSERT_TRUE(texts.has_value()) << "not a well-formed SVG: " << stem << ".svg";
  for (const char* t : {"A scatter", "time (s)", "count", "a", "b", "c", "points"})
    EXPECT_TRUE(plm::testing::contains(*texts, t)) << t;
}

TEST(Figure, GridHasColourBarAndEscapedText) {
  Chart c = grid_chart();
  c.title = "D <similar> & \"different\"";
  const std::string stem = temp_stem("grid");
  auto f = write_figure(c, stem);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  const auto texts = plm::testing::svg_texts(stem + ".svg");
  ASSERT_TRUE(texts.has_value());
  for (const char* t : {"D <similar> & \"different\"", "column", "row", "difference", "0.0", "1.0", "A", "C"})
    EXPECT_TRUE(plm::testing::contains(*texts, t)) << t;
}

TEST(Figure, PdfPageShowsTheCellsWhenRasterised) {
  if (std::string(PLM_PDFTOPPM).find("NOTFOUND") != std::string::npos) GTEST_SKIP() << "pdftoppm not installed";
  Chart c = grid_chart();
  c.grid->values = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // all dark
  const std::string stem = temp_stem("dark");
  auto f = write_figure(c, stem);
  ASSERT_TRUE(f.ok());
  const std::string cmd = std::string("'") + PLM_PDFTOPPM + "' -png -r 72 -singlefile '" + stem + ".pdf' '" + stem + "-page'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto page = plm_test::load_png(stem + "-page.png");
  ASSERT_FALSE(page.empty());
  const unsigned char* px = page.rgb.data();
  long viridis_dark = 0;
  for (long i = 0; i < static_cast<long>(page.w) * page.h; ++i)
    viridis_dark += std::abs(px[3 * i] - 68) < 12 && std::abs(px[3 * i + 1] - 1) < 12 && std::abs(px[3 * i + 2] - 84) < 12;
  EXPECT_GT(static_cast<double>(viridis_dark) / (static_cast<double>(page.w) * page.h), 0.1)
      << "the cells are missing from the PDF";
}

TEST(MotionMapFigure, SharedScaleFixesTheColourBarAndDrawsLines) {
  MotionMap m;
  m.title = "Motion map";
  m.rows = m.cols = 20;
  for (int i = 0; i < 400; ++i) m.values.push_back((i % 20) * 0.01);
  m.row_label = "frame of A", m.col_label = "frame of B";
  m.value_label = "mean joint distance", m.value_unit = "m";
  m.lo = 0, m.hi = 0.5;
  m.diagonals = {5, -5};
  m.diagonal_legend = "detected period";
  const Chart c = motion_map_chart(m);
  EXPECT_EQ(c.grid->hi, 0.5);
  EXPECT_EQ(c.lines.size(), 2u);
  const std::string stem = temp_stem("map");
  ASSERT_TRUE(write_figure(c, stem).ok());
  const auto texts = plm::testing::svg_texts(stem + ".svg");
  ASSERT_TRUE(texts.has_value());
  for (const char* t : {"frame of A (frames)", "frame of B (frames)", "mean joint distance (m)", "detected period", "0.5"})
    EXPECT_TRUE(plm::testing::contains(*texts, t)) << t;
  m.hi = 0;  // own: 0 to the maximum
  EXPECT_NEAR(motion_map_chart(m).grid->hi, 0.19, 1e-12);
}

TEST(Ticks, NiceValuesAndDigits) {
  const auto t = nice_ticks(0, 1);
  ASSERT_GE(t.size(), 3u);
  EXPECT_EQ(t.front().label, "0.0");
  EXPECT_EQ(t.back().label, "1.0");
  const auto counts = nice_ticks(0, 169, 5, true);
  EXPECT_GE(counts.size(), 4u);  // not just 0 and 169
  EXPECT_EQ(counts[1].label, "50");
  EXPECT_EQ(nice_range(0.03, 0.97).second, 1.0);
}

TEST(Labels, PlacedWithoutOverlap) {
  std::vector<Point> at = {{100, 100}, {104, 101}, {98, 103}, {101, 97}};
  std::vector<std::string> texts = {"M4", "M5", "F2 (female)", "M10"};
  const auto placed = place_labels(at, texts, Font{8.5, false}, 3.5, {0, 0, 300, 300});
  ASSERT_EQ(placed.size(), 4u);
  for (size_t i = 0; i < placed.size(); ++i)
    for (size_t j = i + 1; j < placed.size(); ++j) EXPECT_EQ(overlap(placed[i].box, placed[j].box), 0.0) << i << " " << j;
  // Near the edge a label goes inside instead of being cut off.
  const auto edge = place_labels({{295, 150}}, {"F2 (female)"}, Font{8.5, false}, 3.5, {0, 0, 300, 300});
  EXPECT_LE(edge[0].box.x1, 300.0);
}

TEST(Html, EscapeAndRounding) {
  EXPECT_EQ(html_escape("<a & \"b\">'"), "&lt;a &amp; &quot;b&quot;&gt;&#39;");
  EXPECT_EQ(significant(0.893857), "0.894");
  EXPECT_EQ(significant(1234.5), "1230");
  EXPECT_EQ(significant(-0.00012345, 2), "-0.00012");
  EXPECT_EQ(fmt(NAN), "n/a");
}

TEST(Provenance, RecordsBuildCommandLineTimeHostAndInputs) {
  const std::string in = temp_stem("input.txt");
  std::ofstream(in) << "abc";
  const char* argv[] = {"plm-tool", "--out", "my dir", "it's"};
  Provenance p = make_provenance("plm-tool", 4, argv);
  add_input(p, in);
  p.seeds = {{"seed", 7}};
  const auto j = to_json(p);
  EXPECT_EQ(j["tool"], "plm-tool");
  EXPECT_EQ(j["version"], plm::kVersion);
  EXPECT_EQ(j["git_revision"], plm::kGitRevision);
  EXPECT_NE(j["git_revision"], "");
  EXPECT_EQ(j["command_line"], "plm-tool --out 'my dir' 'it'\\''s'");
  const std::string t = j["time_utc"];
  ASSERT_EQ(t.size(), 20u) << t;
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t.back(), 'Z');
  EXPECT_FALSE(j["host"].get<std::string>().empty());
  EXPECT_EQ(j["inputs"][0]["sha256"], "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(j["seeds"]["seed"], 7);
  const std::string html = provenance_html(p);
  EXPECT_NE(html.find("id=\"provenance\""), std::string::npos);
  EXPECT_NE(html.find("&#39;my dir&#39;"), std::string::npos);
}

}  // namespace
