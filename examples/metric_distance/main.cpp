// Loads a fitted metric and a stimulus-set file, prints the perceptual
// distance of two walkers and the nearest neighbour of the first. Links the
// runtime alone (plm::metric): write a built-in set to a file first with
// `plm-stimuli builtin default21 --out SET.json`.
//   metric_distance METRIC.json SET.json A B
#include <cstdio>
#include <limits>
#include <string>

#include "metric/metric.h"
#include "stimuli/stimulus_set.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: metric_distance METRIC.json SET.json A B\n");
    return 2;
  }
  auto metric = plm::Metric::load(argv[1]);
  if (!metric) return std::fprintf(stderr, "%s\n", metric.error().to_string().c_str()), 2;
  auto set = plm::load_stimulus_set(argv[2]);
  if (!set) return std::fprintf(stderr, "%s\n", set.error().to_string().c_str()), 2;
  const plm::Walker* a = set->find(argv[3]);
  const plm::Walker* b = set->find(argv[4]);
  if (!a || !b) return std::fprintf(stderr, "%s: unknown walker id\n", argv[2]), 2;

  std::printf("distance %s %s = %.6f\n", a->id.c_str(), b->id.c_str(), metric->clip_distance(*a, *b));

  // Nearest neighbour of A under the perceptual metric: what a motion
  // database search would return.
  double best = std::numeric_limits<double>::infinity();
  std::string nearest;
  for (const plm::Walker& w : set->walkers) {
    if (w.id == a->id) continue;
    const double d = metric->clip_distance(*a, w);
    if (d < best) best = d, nearest = w.id;
  }
  std::printf("nearest %s = %s (%.6f)\n", a->id.c_str(), nearest.c_str(), best);
  return 0;
}
