#pragma once
// Moved to stimuli/parallel.h (the one worker pool); kept while code moves over.
#include "stimuli/parallel.h"
