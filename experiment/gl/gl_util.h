#pragma once
// Small OpenGL helpers shared by the renderers (context must be current).
#include <string>

#include "stimuli/result.h"

namespace plm {

// Compiles and links a vertex + fragment shader pair. On failure the error's
// file is "opengl", where names the program, message holds the driver's log.
Result<unsigned> link_program(const char* vertex_src, const char* fragment_src, const std::string& name);

}  // namespace plm
