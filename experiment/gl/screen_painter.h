#pragma once
// Paints the study's screens (instructions, fixation, the 2x2 trial grid with
// its selection frames, pause overlay, end) with the mannequin and text
// renderers. Needs a current OpenGL 3.3 core context.
#include <array>
#include <string>

#include "experiment/gl/mannequin_renderer.h"
#include "experiment/gl/text_renderer.h"
#include "experiment/study_config.h"
#include "experiment/trial_scheduler.h"
#include "stimuli/stimulus_set.h"

namespace plm::experiment {

// The renderer's look and camera from the study configuration.
MannequinLook look_from(const StudyConfig& config);
ViewCamera camera_from(const StudyConfig& config);

// Four walkers in the grid, by screen position (null = empty quadrant).
struct GridFrame {
  std::array<const Walker*, 4> walkers{};
  std::array<double, 4> loop_time_s{};  // time into each walker's loop, seconds
  std::array<bool, 4> selected{};
  std::array<std::string, 4> labels;    // drawn at the top of each quadrant when not empty
  std::string banner;                   // drawn at the top centre when not empty ("Practice")
};

class ScreenPainter {
 public:
  Status init(const StudyConfig& config);

  // Grid of four walkers: background, selection frames, mannequins, labels.
  void draw_grid(const GridFrame& frame, int fb_w, int fb_h);
  // A text screen: background and `text` centred; `large` for the fixation count.
  void draw_text_screen(const std::string& text, bool large, int fb_w, int fb_h);
  // Clears to the background colour.
  void clear(int fb_w, int fb_h);

 private:
  float text_scale(int fb_h) const;

  StudyConfig config_;
  MannequinLook look_;
  ViewCamera camera_;
  Rgb selection_{}, text_{};
  MannequinRenderer mannequin_;
  TextRenderer text_renderer_;
};

// Fills `frame` for a trial screen: walkers looked up in `set`, each loop
// time = elapsed_s + phase x period (its logged start phase), selection as shown.
// Returns false when a walker id is not in the set.
bool grid_for_trial(const ScreenState& s, const StimulusSet& set, double elapsed_s, GridFrame& frame);

}  // namespace plm::experiment
