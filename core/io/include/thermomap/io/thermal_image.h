#pragma once
// Lossless 16-bit thermal image files: PNG (libpng) and TIFF (libtiff, any compression libtiff reads,
// e.g. the LZW TIFFs FLIR tools export). Counts are kept exactly as stored; nothing is rescaled.
#include <cstdint>
#include <string>

#include "thermomap/io/types.h"

namespace thermomap {

// 16-bit single-channel PNG. An 8-bit, palette or colour PNG is an InputError naming the file and its
// bit depth / colour type: a thermal frame reduced to 8 bits has lost its radiometry.
ThermalFrame readThermalPng(const std::string& path);
// compression_level 0..9 (zlib); 1 is ~3x faster than the default and only a little larger, which matters
// at 30 frames/s of 640x512.
void writeThermalPng(const std::string& path, const ThermalFrame& frame, int compression_level = 1);

// 16-bit single-sample TIFF (uint16, or int16 reinterpreted as raw bits); strips or tiles.
ThermalFrame readThermalTiff(const std::string& path);
// Written LZW-compressed (lossless) unless compress == false.
void writeThermalTiff(const std::string& path, const ThermalFrame& frame, bool compress = true);

// Chooses PNG or TIFF by the file's signature (falls back to the extension for writing).
ThermalFrame readThermalImage(const std::string& path);
void writeThermalImage(const std::string& path, const ThermalFrame& frame);

// PNG held in memory (e.g. inside a FLIR FFF record). `what` names the source in error messages.
ThermalFrame decodeThermalPng(const std::uint8_t* data, std::size_t size, const std::string& what);

}  // namespace thermomap
