// The FLIR files thermographers have: .seq, .csq (JPEG-LS raw images) and radiometric JPEGs (FFF in FLIR
// APP1 segments). Files written here are read back by our reader and, independently, by ExifTool
// (libimage-exiftool-perl) and OpenCV's JPEG decoder; the real Duo Pro R .fff is read through the same
// entry point. Foreign, truncated and edited files get messages that name the offset or the segment.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <opencv2/imgcodecs.hpp>

#include "test_session_util.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/png.h"

using namespace thermomap;
using thermomap::testutil::errorOf;

namespace {

const std::string kFff = testutil::sharedData("thermal/flirpy_duo_pro_r_frame.fff");

FlirFrame frameWithTime(int w, int h, int seed, std::int64_t utc_ns) {
  FlirFrame f;
  f.raw.width = w;
  f.raw.height = h;
  // A smooth scene plus texture, like a real raw frame: JPEG-LS and PNG must keep every count.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      f.raw.counts.push_back(std::uint16_t(7000 + 3 * x + 2 * y + ((x * 31 + y * 17 + seed * 5) % 23)));
  f.camera.planck = {364058, 1428, 1, -228, 1};
  f.camera.emissivity = 0.95;
  f.camera.reflected_temp_k = 291.15;
  f.camera.camera_model = "A65";
  f.camera.camera_serial_number = "62345";
  f.camera.has_datetime = true;
  f.camera.datetime_utc_ns = utc_ns;
  f.camera.timezone_minutes = -60;
  return f;
}

std::string str(const std::vector<std::uint8_t>& b) { return {b.begin(), b.end()}; }

// ExifTool's value of one tag (-s3: value only), or "" when it has none.
std::string exiftool(const std::string& args, const std::string& file) {
  const std::string cmd = "exiftool -s3 " + args + " '" + file + "' 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  std::size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace

TEST(FlirFile, RealFffThroughTheOneEntryPoint) {
  ASSERT_TRUE(std::filesystem::exists(kFff)) << kFff;
  EXPECT_EQ(sniffFlirFile(kFff), FlirFileKind::Fff);
  const FlirRecording r = readFlirFile(kFff);
  EXPECT_EQ(r.kind, FlirFileKind::Fff);
  ASSERT_EQ(r.frames.size(), 1u);
  // flirpy_duo_pro_r_frame_exif.txt: Date/Time Original 2018:11:05 12:14:43.084+01:00.
  ASSERT_TRUE(r.has_times);
  EXPECT_EQ(r.frames[0].camera.datetime_utc_ns, 1541416483084000000LL);
  EXPECT_EQ(r.frames[0].camera.timezone_minutes, -60);
  EXPECT_EQ(r.frames[0].raw.stamp_ns, 1541416483084000000LL);
}

TEST(FlirFile, CsqJpegLsFramesAreLosslessAndExifToolReadsThem) {
  testutil::TempDir tmp("csq");
  std::string csq;
  const std::int64_t t0 = 1765000000000000000LL;
  for (int i = 0; i < 3; ++i) {
    const auto rec = encodeFlirFff(frameWithTime(64, 48, i, t0 + i * 33000000LL), true, false, FlirRawCoding::JpegLs);
    ASSERT_LT(rec.size(), 64u * 48u * 2u) << "JPEG-LS should compress a smooth frame";
    csq += str(rec);
  }
  testutil::writeText(tmp / "x.csq", csq);
  EXPECT_EQ(sniffFlirFile(tmp / "x.csq"), FlirFileKind::Fff);
  const FlirRecording r = readFlirFile(tmp / "x.csq");
  EXPECT_EQ(r.kind, FlirFileKind::Csq);
  ASSERT_EQ(r.frames.size(), 3u);
  ASSERT_TRUE(r.has_times);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(r.frames[i].raw_was_jpegls);
    EXPECT_EQ(r.frames[i].raw.counts, frameWithTime(64, 48, i, 0).raw.counts) << "frame " << i;
    EXPECT_EQ(r.frames[i].raw.stamp_ns, t0 + i * 33000000LL);
  }
  // ExifTool reads the first record of our CSQ: its Planck constants and raw image size.
  EXPECT_EQ(exiftool("-PlanckR1", tmp / "x.csq"), "364058");
  EXPECT_EQ(exiftool("-RawThermalImageWidth", tmp / "x.csq"), "64");
}

TEST(FlirFile, SeqOfPlainRecords) {
  testutil::TempDir tmp("seq2");
  std::string seq;
  for (int i = 0; i < 4; ++i) seq += str(encodeFlirFff(frameWithTime(32, 24, i, 0), false, false));
  testutil::writeText(tmp / "a.seq", seq);
  const FlirRecording r = readFlirFile(tmp / "a.seq");
  EXPECT_EQ(r.kind, FlirFileKind::Seq);
  EXPECT_EQ(r.frames.size(), 4u);
  EXPECT_FALSE(r.has_times);  // no Date/Time Original written: stamps stay 0
  EXPECT_EQ(r.frames[3].raw.index, 3u);
}

TEST(FlirFile, RadiometricJpegInPiecesReadByUsExifToolAndOpenCv) {
  testutil::TempDir tmp("rjpg");
  // A real visible JPEG (the part any photo viewer shows), then the FFF record in 4 APP1 pieces.
  cv::Mat visible(48, 64, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", visible, jpeg));
  const FlirFrame truth = frameWithTime(160, 120, 7, 1765000123456000000LL);
  const auto fff = encodeFlirFff(truth, true, false, FlirRawCoding::Png);
  const auto rjpg = insertFlirSegments(jpeg, fff, fff.size() / 4 + 1);
  testutil::writeText(tmp / "IR_0001.jpg", str(rjpg));

  EXPECT_EQ(sniffFlirFile(tmp / "IR_0001.jpg"), FlirFileKind::RadiometricJpeg);
  const FlirRecording r = readFlirFile(tmp / "IR_0001.jpg");
  EXPECT_EQ(r.kind, FlirFileKind::RadiometricJpeg);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_TRUE(r.frames[0].raw_was_png);
  EXPECT_EQ(r.frames[0].raw.counts, truth.raw.counts);
  EXPECT_EQ(r.frames[0].camera.datetime_utc_ns, 1765000123456000000LL);

  // Still an ordinary JPEG for a viewer.
  const cv::Mat back = cv::imdecode(rjpg, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 64);
  // ExifTool reassembles the pieces itself: the constants, the raw image type, and the raw PNG, whose
  // byte-swapped samples are the counts we wrote.
  EXPECT_EQ(exiftool("-PlanckR1", tmp / "IR_0001.jpg"), "364058");
  EXPECT_EQ(exiftool("-RawThermalImageType", tmp / "IR_0001.jpg"), "PNG");
  EXPECT_EQ(exiftool("-Emissivity", tmp / "IR_0001.jpg"), "0.95");
  const std::string png = exiftool("-b -RawThermalImage", tmp / "IR_0001.jpg");
  int w = 0, h = 0;
  std::vector<std::uint16_t> px;
  decodePng16(reinterpret_cast<const std::uint8_t*>(png.data()), png.size(), "exiftool output", w, h, px);
  ASSERT_EQ(w, 160);
  ASSERT_EQ(px.size(), truth.raw.counts.size());
  for (std::size_t k = 0; k < px.size(); k += 97) EXPECT_EQ(std::uint16_t(px[k] >> 8 | px[k] << 8), truth.raw.counts[k]);
}

TEST(FlirFile, BadFilesNameTheSegmentOrOffset) {
  testutil::TempDir tmp("flirbad");
  cv::Mat visible(16, 16, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", visible, jpeg));
  const auto fff = encodeFlirFff(frameWithTime(40, 30, 1, 0), true, false, FlirRawCoding::Png);

  // A plain photo: a JPEG, but no temperatures.
  testutil::writeText(tmp / "photo.jpg", str(jpeg));
  EXPECT_EQ(sniffFlirFile(tmp / "photo.jpg"), FlirFileKind::None);
  EXPECT_NE(errorOf([&] { readFlirFile(tmp / "photo.jpg"); }).find("without FLIR APP1"), std::string::npos);

  // A piece lost (e.g. by an editor that rewrote the metadata): piece 1 of 0..2 missing.
  auto three = insertFlirSegments(jpeg, fff, fff.size() / 3 + 1);
  std::vector<std::uint8_t> cut;
  {
    std::size_t pos = 2;
    cut.assign(three.begin(), three.begin() + 2);
    while (pos + 4 < three.size() && three[pos] == 0xff && three[pos + 1] == 0xe1) {
      const std::size_t len = std::size_t(three[pos + 2]) << 8 | three[pos + 3];
      if (three[pos + 10] != 1) cut.insert(cut.end(), three.begin() + pos, three.begin() + pos + 2 + len);
      pos += 2 + len;
    }
    cut.insert(cut.end(), three.begin() + pos, three.end());
  }
  testutil::writeText(tmp / "lost.jpg", str(cut));
  const std::string lost = errorOf([&] { readFlirFile(tmp / "lost.jpg"); });
  EXPECT_NE(lost.find("piece 1 of pieces 0..2 is missing"), std::string::npos) << lost;
  EXPECT_NE(lost.find("lost.jpg"), std::string::npos) << lost;

  // Truncated inside an APP1 segment: the segment and its offset are named.
  const std::string trunc = str(three).substr(0, 300);
  testutil::writeText(tmp / "trunc.jpg", trunc);
  const std::string t = errorOf([&] { readFlirFile(tmp / "trunc.jpg"); });
  EXPECT_NE(t.find("segment 0xFFE1 at offset 2"), std::string::npos) << t;

  // A CSQ whose JPEG-LS stream is damaged: named as JPEG-LS with its offset, never a crash.
  auto csq = encodeFlirFff(frameWithTime(40, 30, 2, 0), true, false, FlirRawCoding::JpegLs);
  for (std::size_t k = 64 + 64 + 32 + 40; k < 64 + 64 + 32 + 120 && k < csq.size(); ++k) csq[k] ^= 0x5a;
  testutil::writeText(tmp / "bad.csq", str(csq));
  const std::string j = errorOf([&] { readFlirFile(tmp / "bad.csq"); });
  EXPECT_NE(j.find("JPEG-LS"), std::string::npos) << j;
  EXPECT_NE(j.find("offset 160"), std::string::npos) << j;

  // Foreign bytes.
  testutil::writeText(tmp / "x.seq", "GIF89a......");
  EXPECT_EQ(sniffFlirFile(tmp / "x.seq"), FlirFileKind::None);
  EXPECT_NE(errorOf([&] { readFlirFile(tmp / "x.seq"); }).find("not a FLIR file"), std::string::npos);
  EXPECT_NE(errorOf([&] { readFlirFile(tmp / "nope.seq"); }).find("cannot open"), std::string::npos);
}

// Damaged files of every kind (bit flips, cut, spliced, random length fields): the reader either reads
// them or throws InputError; it never crashes, hangs or throws anything else. Deterministic mutations.
TEST(FlirFile, MutatedFilesOnlyEverGiveInputError) {
  cv::Mat visible(24, 32, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", visible, jpeg));
  const FlirFrame f = frameWithTime(48, 32, 3, 1765000000000000000LL);
  std::vector<std::vector<std::uint8_t>> seeds;
  seeds.push_back(insertFlirSegments(jpeg, encodeFlirFff(f, true, false, FlirRawCoding::Png), 900));
  auto csq = encodeFlirFff(f, true, false, FlirRawCoding::JpegLs);
  const auto csq2 = encodeFlirFff(frameWithTime(48, 32, 4, 0), false, true, FlirRawCoding::JpegLs);
  csq.insert(csq.end(), csq2.begin(), csq2.end());
  seeds.push_back(csq);
  seeds.push_back(encodeFlirFff(f, false, false, FlirRawCoding::Raw16));
  std::mt19937 rng(12345);
  int read = 0, refused = 0;
  for (int run = 0; run < 1500; ++run) {
    std::vector<std::uint8_t> b = seeds[std::size_t(run) % seeds.size()];
    const int ops = 1 + int(rng() % 4);
    for (int k = 0; k < ops && !b.empty(); ++k) {
      const std::size_t n = b.size();
      switch (rng() % 4) {
        case 0:
          for (int i = 0; i < 6; ++i) b[rng() % n] ^= std::uint8_t(1u << (rng() % 8));
          break;
        case 1:
          b.resize(rng() % n);
          break;
        case 2: {
          const std::size_t at = rng() % (n > 4 ? n - 4 : 1);
          const std::uint32_t v = rng();
          for (int i = 0; i < 4 && at + i < n; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
          break;
        }
        case 3: {
          const std::size_t a = rng() % n, len = 1 + rng() % std::min<std::size_t>(n - a, 512);
          b.erase(b.begin() + long(a), b.begin() + long(a + len));
          break;
        }
      }
    }
    try {
      const FlirRecording r = parseFlirBytes(b.data(), b.size(), "mutant");
      for (const auto& fr : r.frames) ASSERT_EQ(fr.raw.counts.size(), std::size_t(fr.raw.width) * fr.raw.height);
      ++read;
    } catch (const InputError& e) {
      ASSERT_NE(std::string(e.what()).find("mutant"), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(refused, 100);  // the mutations do damage...
  EXPECT_GT(read, 10);      // ...and some leave a readable file (pixel flips)
}
