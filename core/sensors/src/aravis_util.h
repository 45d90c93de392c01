#pragma once
// Small helpers around Aravis/GLib, private to core/sensors (never included by a public header).
#include <arv.h>

#include <string>

namespace thermomap::arvutil {

inline std::string str(const char* s) { return s ? std::string(s) : std::string(); }

// The message of a GError, which is freed.
inline std::string take(GError*& err) {
  if (!err) return "unknown error";
  std::string m = err->message ? err->message : "unknown error";
  g_clear_error(&err);
  return m;
}

inline bool hasFeature(ArvCamera* camera, const char* name) {
  ArvDevice* dev = arv_camera_get_device(camera);
  return dev && arv_device_get_feature(dev, name) != nullptr && arv_device_is_feature_available(dev, name, nullptr);
}

// A float or integer feature as a double (0 when unreadable).
inline double number(ArvCamera* camera, const char* name) {
  ArvDevice* dev = arv_camera_get_device(camera);
  ArvGcNode* node = dev ? arv_device_get_feature(dev, name) : nullptr;
  if (!node) return 0;
  GError* err = nullptr;
  double v = 0;
  if (ARV_IS_GC_FLOAT(node)) v = arv_gc_float_get_value(ARV_GC_FLOAT(node), &err);
  else if (ARV_IS_GC_INTEGER(node)) v = double(arv_gc_integer_get_value(ARV_GC_INTEGER(node), &err));
  if (err) {
    g_clear_error(&err);
    return 0;
  }
  return v;
}

}  // namespace thermomap::arvutil
