// Truth kind "metric": a fitted metric file from metric/ (only in builds with plm_metric).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "experiment/observer.h"
#include "schema/session_db.h"

#if PLM_HAVE_METRIC
#include "metric/metric.h"
#include "stimuli/procedural_walker.h"
#endif

using namespace plm::experiment;

TEST(SimulatedObserverMetric, TruthIsTheMetricsClipDistance) {
#if PLM_HAVE_METRIC
  auto set = *plm::open_stimulus_set("default21");
  // Keep the test quick: four walkers, a coarse resampling.
  set.walkers.resize(4);
  plm::Metric m;
  plm::MetricTerm term;
  term.component = plm::Component::angles;
  term.shaping = plm::Shaping::squared;
  term.group_weights.assign(size_t(m.groups.group_count()), 1.0);
  m.terms.push_back(term);
  m.samples_per_cycle = 20;
  auto path = (std::filesystem::temp_directory_path() / ("plm-metric-" + plm::schema::new_uuid() + ".json")).string();
  ASSERT_TRUE(m.save(path).ok());
  ObserverConfig c;
  c.truth_kind = TruthKind::metric;
  c.truth_path = path;
  auto o = SimulatedObserver::create(c, set, 1);
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  const auto& a = set.walkers[0];
  const auto& b = set.walkers[2];
  EXPECT_NEAR(o->truth(a.id, b.id), m.clip_distance(a, b), 1e-9);
  EXPECT_GT(o->truth(a.id, b.id), 0.0);
  EXPECT_EQ(o->truth(a.id, a.id), 0.0);
  // A broken metric file is an error naming the file.
  std::filesystem::path broken = path + ".broken.json";
  { std::ofstream(broken) << "{\"terms\": 3}"; }
  c.truth_path = broken.string();
  auto e = SimulatedObserver::create(c, set, 1);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().to_string().find(broken.string()), std::string::npos);
  std::filesystem::remove(path);
  std::filesystem::remove(broken);
#else
  GTEST_SKIP() << "built without plm_metric (truth kind metric unavailable)";
#endif
}
