// Which of a shader's results its lights can change. A renderer that runs a
// surface shader only for one result (its Oi at a transmission ray's hit)
// need not run the lights, with their shadow rays, when that result cannot
// depend on them: with N shadowing lights every hit of every shadow ray
// would otherwise run all N lights again.
#pragma once

#include <string>

#include "renderer/sl/program.h"

namespace shl::sl {

// Whether the final value of global `output` ("Oi") may depend on what the
// lights give: their L, Cl, Ol, ambient(), diffuse(), specular(), phong(),
// lightsource(), the masks and the number of iterations of illuminance
// loops. Conservative: true unless no chain of writes leads from a light to
// `output`, where every if, loop and gather condition and every input of a
// call with effects beyond its results (bake3d, printf) counts as read by
// the output, a return inside an illuminance loop or a random() call there
// (it moves every later call's values) makes the answer true. A program
// without `output` as a global gives false.
bool OutputDependsOnLights(const Program& p, const std::string& output);

}  // namespace shl::sl
