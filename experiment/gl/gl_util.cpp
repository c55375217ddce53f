#include "experiment/gl/gl_util.h"

#include <epoxy/gl.h>

namespace plm {

namespace {

std::string first_line(std::string log) {
  // One line for the user: the driver's log can span many.
  const auto nl = log.find('\n');
  if (nl != std::string::npos) log.resize(nl);
  return log;
}

Result<unsigned> compile(GLenum type, const char* src, const std::string& name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    return InputError{"opengl", name, std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                                          " shader does not compile: " + first_line(log)};
  }
  return unsigned(s);
}

}  // namespace

Result<unsigned> link_program(const char* vertex_src, const char* fragment_src, const std::string& name) {
  auto vs = compile(GL_VERTEX_SHADER, vertex_src, name);
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, fragment_src, name);
  if (!fs) {
    glDeleteShader(*vs);
    return fs.error();
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, *vs);
  glAttachShader(p, *fs);
  glLinkProgram(p);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    return InputError{"opengl", name, "program does not link: " + first_line(log)};
  }
  return unsigned(p);
}

}  // namespace plm
