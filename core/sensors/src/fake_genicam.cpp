// The test rig camera's GenICam description: see fake_genicam.h.
#include "fake_genicam.h"

#include <cmath>
#include <cstring>
#include <regex>
#include <sstream>
#include <utility>
#include <vector>

#include "thermomap/io/types.h"

namespace thermomap::fakegenicam {
namespace {

// Free register space of Aravis's fake camera (its own registers end below 0x400; its memory is 64 KiB).
constexpr guint32 kLinearModeReg = 0x8000, kLinearResolutionReg = 0x8004, kIrFormatReg = 0x8008;
constexpr guint32 kPlanckRegs = 0x8010;  // R, B, F, O: 8-byte IEEE doubles
const char* const kPlanckNames[4] = {"R", "B", "F", "O"};

std::string intReg(const std::string& name, guint32 address) {
  std::ostringstream s;
  s << "\t<IntReg Name=\"" << name << "\" NameSpace=\"Custom\">\n\t\t<Address>0x" << std::hex << address << std::dec
    << "</Address>\n\t\t<Length>4</Length>\n\t\t<AccessMode>RW</AccessMode>\n\t\t<pPort>Device</pPort>\n"
    << "\t\t<Sign>Unsigned</Sign>\n\t\t<Endianess>BigEndian</Endianess>\n\t</IntReg>\n";
  return s.str();
}

std::string enumeration(const std::string& name, const std::string& reg,
                        const std::vector<std::pair<std::string, int>>& entries) {
  std::ostringstream s;
  s << "\t<Enumeration Name=\"" << name << "\" NameSpace=\"Custom\">\n";
  for (const auto& [entry, value] : entries)
    s << "\t\t<EnumEntry Name=\"" << entry << "\" NameSpace=\"Custom\">\n\t\t\t<Value>" << value
      << "</Value>\n\t\t</EnumEntry>\n";
  s << "\t\t<pValue>" << reg << "</pValue>\n\t</Enumeration>\n";
  return s.str();
}

// The features a FLIR camera describes its radiometry with. Ax5 (A35/A65 ...): TemperatureLinearMode
// (a Boolean) and TemperatureLinearResolution (Low 0.4 K, High 0.04 K a count), and the Planck constants R, B,
// F, O of its raw output. A50/A70/A400/A700 (Spinnaker): IRFormat (Radiometric, TemperatureLinear100mK,
// TemperatureLinear10mK) and the same constants.
std::string radiometryNodes(const FakeGigeCameraOptions& o) {
  std::ostringstream s;
  s << "\t<!-- Radiometry (FLIR-style features, ThermoMap's test rig) -->\n\n"
    << "\t<Category Name=\"RadiometryControl\" NameSpace=\"Custom\">\n";
  if (o.radiometry_features == FakeGigeCameraOptions::RadiometryFeatures::Ax5)
    s << "\t\t<pFeature>TemperatureLinearMode</pFeature>\n\t\t<pFeature>TemperatureLinearResolution</pFeature>\n";
  else
    s << "\t\t<pFeature>IRFormat</pFeature>\n";
  for (const char* n : kPlanckNames) s << "\t\t<pFeature>" << n << "</pFeature>\n";
  s << "\t</Category>\n\n";
  if (o.radiometry_features == FakeGigeCameraOptions::RadiometryFeatures::Ax5) {
    s << "\t<Boolean Name=\"TemperatureLinearMode\" NameSpace=\"Custom\">\n\t\t<pValue>TemperatureLinearModeReg</pValue>\n"
      << "\t\t<OnValue>1</OnValue>\n\t\t<OffValue>0</OffValue>\n\t</Boolean>\n"
      << intReg("TemperatureLinearModeReg", kLinearModeReg)
      << enumeration("TemperatureLinearResolution", "TemperatureLinearResolutionReg", {{"Low", 0}, {"High", 1}})
      << intReg("TemperatureLinearResolutionReg", kLinearResolutionReg);
  } else {
    s << enumeration("IRFormat", "IRFormatReg",
                     {{"Radiometric", 0}, {"TemperatureLinear100mK", 1}, {"TemperatureLinear10mK", 2}})
      << intReg("IRFormatReg", kIrFormatReg);
  }
  for (int i = 0; i < 4; ++i) {
    s << "\t<FloatReg Name=\"" << kPlanckNames[i] << "\" NameSpace=\"Custom\">\n\t\t<Address>0x" << std::hex
      << (kPlanckRegs + 8 * i) << std::dec << "</Address>\n\t\t<Length>8</Length>\n\t\t<AccessMode>RO</AccessMode>\n"
      << "\t\t<pPort>Device</pPort>\n\t\t<Endianess>BigEndian</Endianess>\n\t</FloatReg>\n";
  }
  return s.str();
}

void writeBe32(ArvFakeCamera* c, guint32 address, guint32 v) {
  const guint32 be = GUINT32_TO_BE(v);
  arv_fake_camera_write_memory(c, address, 4, &be);
}

void writeBeDouble(ArvFakeCamera* c, guint32 address, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  const std::uint64_t be = GUINT64_TO_BE(bits);
  arv_fake_camera_write_memory(c, address, 8, &be);
}

}  // namespace

std::string xmlFor(const FakeGigeCameraOptions& o) {
  if (!o.mono8_only && !o.radiometry) return {};
  ArvFakeCamera* c = arv_fake_camera_new(o.serial.c_str());
  size_t n = 0;
  const char* xml = arv_fake_camera_get_genicam_xml(c, &n);
  std::string s(xml ? xml : "", xml ? n : 0);
  g_object_unref(c);
  if (o.mono8_only) s = std::regex_replace(s, std::regex("<EnumEntry Name=\"Mono16\"[\\s\\S]*?</EnumEntry>"), "");
  if (o.radiometry) {
    const auto port = s.find("\t<!-- Port -->");
    const auto root = s.find("<pFeature>Debug</pFeature>");
    if (port == std::string::npos || root == std::string::npos)
      throw InputError("fake camera: Aravis's GenICam description has no Port or Root category to extend");
    s.insert(port, radiometryNodes(o));
    s.insert(root, "<pFeature>RadiometryControl</pFeature>\n\t\t");
  }
  return s;
}

void writeRadiometry(ArvFakeCamera* c, const FakeGigeCameraOptions& o) {
  if (!o.radiometry) return;
  const Radiometry& r = *o.radiometry;
  const bool linear = r.mode == Radiometry::Mode::TemperatureLinear;
  if (o.radiometry_features == FakeGigeCameraOptions::RadiometryFeatures::Ax5) {
    writeBe32(c, kLinearModeReg, linear ? 1 : 0);
    writeBe32(c, kLinearResolutionReg, linear && r.kelvin_per_count > 0.1 ? 0 : 1);
  } else {
    writeBe32(c, kIrFormatReg, !linear ? 0 : r.kelvin_per_count > 0.05 ? 1 : 2);
  }
  // The raw-output model depends on R1 / R2 only: a camera gives it as one R.
  const PlanckConstants& p = r.planck;
  const double values[4] = {p.R2 != 0 ? p.R1 / p.R2 : p.R1, p.B, p.F, p.O};
  for (int i = 0; i < 4; ++i) writeBeDouble(c, kPlanckRegs + 8 * i, values[i]);
}

}  // namespace thermomap::fakegenicam
