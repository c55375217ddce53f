#pragma once
// The OpenGL context the render thread draws the session window with.
//
// On X11 it lives on the render thread's own connection to the X server (a
// GLX context made current on the GLFW window by its id), so the driver's
// round trips while drawing and swapping never touch the connection the input
// thread reads events from: no input event is read into the wrong queue or
// waits behind a swap. Elsewhere, or when no matching GLX configuration
// exists, it falls back to the window's own GLFW context.
#include <memory>
#include <string>

struct GLFWwindow;

namespace plm::experiment {

// Makes `on_lost` (which must not return) Xlib's I/O error handler for every
// X connection of the process, or restores the previous handler (nullptr).
// Xlib's default handler calls exit(), which run on the two threads that
// each hold a connection at once, crashes the process.
void set_x_connection_lost_handler(void (*on_lost)());

class RenderContext {
 public:
  // Call on the thread that will render. Never fails: falls back to GLFW.
  static std::unique_ptr<RenderContext> create(GLFWwindow* window);
  virtual ~RenderContext() = default;

  virtual void swap() = 0;
  virtual void set_swap_interval(int interval) = 0;
  // Makes no context current on this thread (before destruction).
  virtual void release() = 0;
  // "own X connection" or "GLFW context" (DisplayInfo::render_context).
  virtual std::string kind() const = 0;
  // True when drawing and swapping use the input thread's X connection (and
  // may read its events into Xlib's queue).
  virtual bool shares_input_connection() const = 0;
};

}  // namespace plm::experiment
