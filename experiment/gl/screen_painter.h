#pragma once
// Paints the study's screens (instructions, fixation, the 2x2 trial grid with
// its selection frames, pause overlay, end) with the mannequin and text
// renderers. Needs a current OpenGL 3.3 core context.
#include <array>
#include <string>

#include "experiment/gl/mannequin_renderer.h"
#include "experiment/gl/text_renderer.h"
#include "experiment/participant_form.h"
#include "experiment/study_config.h"
#include "experiment/visual_angle.h"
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
  // A text screen: background and `text` (markup, experiment/screen_text.h)
  // centred, wrapped to 90 % of the width; `large` for the fixation count.
  void draw_text_screen(const std::string& text, bool large, int fb_w, int fb_h);
  // Clears to the background colour.
  void clear(int fb_w, int fb_h);
  // The participant form under its heading (markup); `layout` is where its
  // parts were drawn (the window hit-tests clicks against it).
  void draw_form(const ParticipantForm& form, const std::string& heading, int fb_w, int fb_h, FormLayout& layout);

  // Walkers sized in degrees of visual angle when `g.known`
  // (experiment/visual_angle.h); otherwise (the default) each fills its
  // quadrant as the camera's field of view makes it.
  void set_screen_geometry(const ScreenGeometry& g) { geometry_ = g; }
  const ScreenGeometry& screen_geometry() const { return geometry_; }
  // The standing mannequin's height in pixels as draw_grid draws it.
  double walker_height_px(int fb_w, int fb_h) const;

 private:
  // Where walker p goes: its selection frame, its viewport and its camera.
  struct Cell {
    PixelRect frame, viewport;
    ViewCamera camera;
    bool fixed_size = false;  // sized in degrees: selection must not shrink the figure
  };
  Cell cell(int position, int fb_w, int fb_h) const;
  float text_px(int fb_h) const;  // font size of screen text, pixels

  StudyConfig config_;
  MannequinLook look_;
  ViewCamera camera_;
  Rgb selection_{}, text_{}, error_{};
  MannequinRenderer mannequin_;
  TextRenderer text_renderer_;
  ScreenGeometry geometry_;
};

// Fills `frame` for a trial screen: walkers looked up in `set`, each loop
// time = elapsed_s + phase x period (its logged start phase), selection as shown.
// Returns false when a walker id is not in the set.
bool grid_for_trial(const ScreenState& s, const StimulusSet& set, double elapsed_s, GridFrame& frame);

}  // namespace plm::experiment
