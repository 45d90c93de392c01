#include "pcap_frames_source.h"

#include <filesystem>

#include "thermomap/io/frame_folder.h"

namespace thermomap::cli {
namespace {

class PcapFramesSource : public SensorSource {
 public:
  PcapFramesSource(const std::string& pcap, const std::string& frames, const std::string& calib)
      : calib_(loadCalibrationYaml(calib)), reader_(pcap, frames, calib_.time_offset_s), pcap_(pcap) {
    const FrameFolder& f = reader_.frames();
    if (calib_.camera.width != f.width() || calib_.camera.height != f.height())
      throw InputError(calib + ": camera " + std::to_string(calib_.camera.width) + "x" +
                       std::to_string(calib_.camera.height) + "; expected the frames' size " + std::to_string(f.width()) +
                       "x" + std::to_string(f.height()) + " (" + frames + ")");
  }
  bool next(SensorItem& item) override {
    item = SensorItem{};
    return reader_.next(item.frame, item.scan);
  }
  const RigCalibration& calibration() const override { return calib_; }
  std::size_t frameCount() const override { return reader_.frames().frames().size(); }
  std::string description() const override { return "pcap " + pcap_ + " with frames " + reader_.frames().dir(); }

 private:
  RigCalibration calib_;
  PcapFramesReader reader_;
  std::string pcap_;
};

}  // namespace

std::unique_ptr<SensorSource> openPcapFramesSource(const std::string& pcap, const std::string& frames_dir,
                                                   const std::string& calib) {
  if (!std::filesystem::is_regular_file(pcap)) throw InputError(pcap + ": no such pcap file");
  const PcapFramesLayout lay = locatePcapFrames(pcap, frames_dir, calib);
  if (lay.frames_dir.empty())
    throw InputError(pcap + ": no folder of 16-bit frames (looked for " + joinAlternatives(lay.frames_dirs_tried) +
                     "); pass --frames DIR");
  if (lay.calibration.empty())
    throw InputError(pcap + ": no rig calibration (looked for " + joinAlternatives(lay.calibrations_tried) +
                     "); pass --calib FILE");
  return std::make_unique<PcapFramesSource>(pcap, lay.frames_dir, lay.calibration);
}

}  // namespace thermomap::cli
