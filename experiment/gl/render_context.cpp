// Kept apart from the rest of the front end: Xlib's macros (Status, None,
// Bool) would collide with the project's names.
#include "experiment/gl/render_context.h"

#include <epoxy/gl.h>
#include <epoxy/glx.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// GLFW's X11 native access (glfw3native.h would also pull in the XRandR
// headers for its monitor functions, which this file does not use).
extern "C" {
Display* glfwGetX11Display(void);
::Window glfwGetX11Window(GLFWwindow* window);
}

#include <cstdlib>
#include <cstring>

namespace plm::experiment {

namespace {

class GlfwContext : public RenderContext {
 public:
  explicit GlfwContext(GLFWwindow* w) : window_(w) { glfwMakeContextCurrent(w); }
  void swap() override { glfwSwapBuffers(window_); }
  void set_swap_interval(int i) override { glfwSwapInterval(i); }
  void release() override { glfwMakeContextCurrent(nullptr); }
  std::string kind() const override { return "GLFW context"; }
  bool shares_input_connection() const override { return true; }

 private:
  GLFWwindow* window_;
};

class OwnConnectionContext : public RenderContext {
 public:
  OwnConnectionContext(Display* d, ::Window w, GLXContext c) : display_(d), window_(w), context_(c) {}
  ~OwnConnectionContext() override {
    release();
    glXDestroyContext(display_, context_);
    XCloseDisplay(display_);
  }
  void swap() override { glXSwapBuffers(display_, window_); }
  void set_swap_interval(int i) override {
    const int screen = DefaultScreen(display_);
    if (epoxy_has_glx_extension(display_, screen, "GLX_EXT_swap_control"))
      glXSwapIntervalEXT(display_, window_, i);
    else if (epoxy_has_glx_extension(display_, screen, "GLX_MESA_swap_control"))
      glXSwapIntervalMESA(static_cast<unsigned>(i));
  }
  void release() override { glXMakeCurrent(display_, 0, nullptr); }
  std::string kind() const override { return "own X connection"; }
  bool shares_input_connection() const override { return false; }

 private:
  Display* display_;
  ::Window window_;
  GLXContext context_;
};

int attrib(Display* d, GLXFBConfig c, int name) {
  int v = 0;
  glXGetFBConfigAttrib(d, c, name, &v);
  return v;
}

// A double-buffered RGBA window configuration of the window's own visual with
// a depth buffer; no stencil preferred (nothing uses it, and clearing a
// depth-only buffer is cheaper on software renderers).
GLXFBConfig pick_config(Display* d, VisualID visual) {
  int n = 0;
  GLXFBConfig* all = glXGetFBConfigs(d, DefaultScreen(d), &n);
  GLXFBConfig best = nullptr;
  int best_score = -1;
  for (int i = 0; i < n; ++i) {
    GLXFBConfig c = all[i];
    if (static_cast<VisualID>(attrib(d, c, GLX_VISUAL_ID)) != visual) continue;
    if (!attrib(d, c, GLX_DOUBLEBUFFER) || !(attrib(d, c, GLX_RENDER_TYPE) & GLX_RGBA_BIT) ||
        !(attrib(d, c, GLX_DRAWABLE_TYPE) & GLX_WINDOW_BIT) || attrib(d, c, GLX_DEPTH_SIZE) < 16)
      continue;
    const int score = (attrib(d, c, GLX_DEPTH_SIZE) >= 24 ? 2 : 0) + (attrib(d, c, GLX_STENCIL_SIZE) == 0 ? 1 : 0) -
                      (attrib(d, c, GLX_SAMPLES) > 0 ? 4 : 0);
    if (score > best_score) best = c, best_score = score;
  }
  if (all) XFree(all);
  return best;
}

// An X error while probing (no such configuration, a driver refusing the
// context) must make us fall back, not end the process (Xlib's default).
bool g_x_error = false;
int note_x_error(Display*, XErrorEvent*) {
  g_x_error = true;
  return 0;
}

std::unique_ptr<RenderContext> own_connection(GLFWwindow* window) {
  Display* shared = glfwGetX11Display();
  if (!shared) return nullptr;
  const ::Window xid = glfwGetX11Window(window);
  Display* d = XOpenDisplay(DisplayString(shared));
  if (!d) return nullptr;
  auto fail = [&]() -> std::unique_ptr<RenderContext> {
    XCloseDisplay(d);
    return nullptr;
  };
  XWindowAttributes wa{};
  if (!XGetWindowAttributes(d, xid, &wa) || !wa.visual) return fail();
  GLXFBConfig config = pick_config(d, XVisualIDFromVisual(wa.visual));
  if (!config || !epoxy_has_glx_extension(d, DefaultScreen(d), "GLX_ARB_create_context_profile")) return fail();
  const int attribs[] = {GLX_CONTEXT_MAJOR_VERSION_ARB, 3, GLX_CONTEXT_MINOR_VERSION_ARB, 3,
                         GLX_CONTEXT_PROFILE_MASK_ARB, GLX_CONTEXT_CORE_PROFILE_BIT_ARB,
                         GLX_CONTEXT_FLAGS_ARB, GLX_CONTEXT_FORWARD_COMPATIBLE_BIT_ARB, 0};
  g_x_error = false;
  auto* previous = XSetErrorHandler(note_x_error);
  GLXContext ctx = glXCreateContextAttribsARB(d, config, nullptr, True, attribs);
  XSync(d, False);
  XSetErrorHandler(previous);
  if (!ctx || g_x_error) {
    if (ctx) glXDestroyContext(d, ctx);
    return fail();
  }
  if (!glXMakeCurrent(d, xid, ctx)) {
    glXDestroyContext(d, ctx);
    return fail();
  }
  return std::make_unique<OwnConnectionContext>(d, xid, ctx);
}

void (*g_on_lost)() = nullptr;
XIOErrorHandler g_previous_io_handler = nullptr;

int on_x_io_error(Display*) {
  if (g_on_lost) g_on_lost();  // does not return
  std::abort();
}

}  // namespace

void set_x_connection_lost_handler(void (*on_lost)()) {
  g_on_lost = on_lost;
  if (on_lost) {
    XIOErrorHandler previous = XSetIOErrorHandler(on_x_io_error);
    if (previous != on_x_io_error) g_previous_io_handler = previous;
  } else {
    XSetIOErrorHandler(g_previous_io_handler);
  }
}

std::unique_ptr<RenderContext> RenderContext::create(GLFWwindow* window) {
  // PLM_RENDER_CONNECTION=shared: draw with the GLFW context (troubleshooting,
  // and measuring what the own connection buys).
  const char* choice = std::getenv("PLM_RENDER_CONNECTION");
  if (choice && std::strcmp(choice, "shared") == 0) return std::make_unique<GlfwContext>(window);
  if (auto own = own_connection(window)) return own;
  return std::make_unique<GlfwContext>(window);
}

}  // namespace plm::experiment
