#pragma once
// The test rig camera's GenICam description (private to core/sensors): Aravis's own fake camera XML, edited
// to offer only Mono8, or extended with the radiometric features a FLIR camera carries, whose values live in
// the fake camera's register memory like any other feature's.
#include <arv.h>

#include <string>

#include "thermomap/sensors/fake_gige_camera.h"

namespace thermomap::fakegenicam {

// "" when Aravis's own description serves as is.
std::string xmlFor(const FakeGigeCameraOptions& options);
// Writes the radiometric features' values (big-endian, as the XML declares them) into the camera's memory.
void writeRadiometry(ArvFakeCamera* camera, const FakeGigeCameraOptions& options);

}  // namespace thermomap::fakegenicam
