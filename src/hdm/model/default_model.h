#pragma once
// The default body: the paper's Fig. 1 model (21 segments, 20 joints, 48 internal DOF plus the 6-DOF
// root) with the segment shapes, sizes, joint types and ranges of the original HDM, de Leva (1996)
// mass fractions for the optional mass model, and the CMU 41-marker set with template offsets.
// The layout and sign convention are documented in docs/model.md.
#include "hdm/model/model_spec.h"

namespace hdm {

// The default model spec. Its markers are the built-in "cmu41" marker set.
ModelSpec default_model_spec();

}  // namespace hdm
