#include "thermomap/calib/chessboard.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cv_util.h"

namespace thermomap {

GrayImage GrayImage::fromFrame(const ThermalFrame& f) {
  GrayImage g;
  g.width = f.width;
  g.height = f.height;
  g.bits = 16;
  g.pixels = f.counts;
  return g;
}

GrayImage GrayImage::fromGray8(const std::uint8_t* data, int width, int height) {
  GrayImage g;
  g.width = width;
  g.height = height;
  g.bits = 8;
  g.pixels.assign(data, data + std::size_t(width) * height);
  return g;
}

GrayImage loadGrayImage(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw InputError(path + ": cannot read image (expected an 8- or 16-bit PNG/TIFF/JPEG)");
  GrayImage g;
  g.width = m.cols;
  g.height = m.rows;
  if (m.depth() == CV_8U) {
    g.bits = 8;
  } else if (m.depth() == CV_16U) {
    g.bits = 16;
  } else {
    throw InputError(path + ": unsupported pixel depth (expected 8 or 16 bits per pixel)");
  }
  cv::Mat m16;
  m.convertTo(m16, CV_16U);
  g.pixels.resize(std::size_t(g.width) * g.height);
  for (int y = 0; y < g.height; ++y) {
    const auto* row = m16.ptr<std::uint16_t>(y);
    std::copy(row, row + g.width, g.pixels.begin() + std::size_t(y) * g.width);
  }
  return g;
}

namespace calib_detail {

// Percentiles of the pixels (optionally only where mask != 0) from a 16-bit histogram.
void percentileRange(const cv::Mat& img16, const cv::Mat& mask, double low_pct, double high_pct, double& lo,
                     double& hi) {
  std::vector<std::uint32_t> hist(65536, 0);
  std::uint64_t n = 0;
  for (int y = 0; y < img16.rows; ++y) {
    const auto* row = img16.ptr<std::uint16_t>(y);
    const std::uint8_t* mrow = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < img16.cols; ++x) {
      if (mrow && !mrow[x]) continue;
      ++hist[row[x]];
      ++n;
    }
  }
  lo = hi = 0;
  if (n == 0) return;
  const double nlo = low_pct / 100.0 * double(n), nhi = high_pct / 100.0 * double(n);
  std::uint64_t c = 0;
  bool have_lo = false;
  for (int v = 0; v < 65536; ++v) {
    c += hist[v];
    if (!have_lo && double(c) > nlo) {
      lo = v;
      have_lo = true;
    }
    if (double(c) >= nhi) {
      hi = v;
      break;
    }
  }
  if (hi <= lo) hi = lo + 1;
}

cv::Mat stretch(const cv::Mat& img16, double lo, double hi) {
  cv::Mat out;
  const double scale = 255.0 / std::max(1.0, hi - lo);
  img16.convertTo(out, CV_8U, scale, -lo * scale);  // saturates outside [lo, hi]
  return out;
}

cv::Mat toMat16(const GrayImage& g) {
  cv::Mat m(g.height, g.width, CV_16U);
  for (int y = 0; y < g.height; ++y)
    std::copy(g.pixels.begin() + std::size_t(y) * g.width, g.pixels.begin() + std::size_t(y + 1) * g.width,
              m.ptr<std::uint16_t>(y));
  return m;
}

}  // namespace calib_detail

using namespace calib_detail;

std::vector<std::uint8_t> stretchTo8Bit(const GrayImage& image, double low_percentile, double high_percentile) {
  cv::Mat m16 = toMat16(image);
  double lo, hi;
  percentileRange(m16, cv::Mat(), low_percentile, high_percentile, lo, hi);
  cv::Mat s = stretch(m16, lo, hi);
  return std::vector<std::uint8_t>(s.datastart, s.dataend);
}

ChessboardDetector::ChessboardDetector(const BoardSpec& board, const ChessboardDetectorOptions& options)
    : board_(board), options_(options) {}

namespace {

// The board area in the image: the inner-corner grid extended by one square on every side.
cv::Mat boardMask(const std::vector<cv::Point2f>& c, int cols, int rows, cv::Size size) {
  auto at = [&](int r, int k) { return c[std::size_t(r) * cols + k]; };
  auto extend = [](cv::Point2f corner, cv::Point2f toward_inside_a, cv::Point2f toward_inside_b) {
    // corner - (a - corner) - (b - corner): one square outwards along both grid directions
    return corner - (toward_inside_a - corner) - (toward_inside_b - corner);
  };
  std::vector<cv::Point> poly;
  poly.push_back(extend(at(0, 0), at(0, 1), at(1, 0)));
  poly.push_back(extend(at(0, cols - 1), at(0, cols - 2), at(1, cols - 1)));
  poly.push_back(extend(at(rows - 1, cols - 1), at(rows - 1, cols - 2), at(rows - 2, cols - 1)));
  poly.push_back(extend(at(rows - 1, 0), at(rows - 1, 1), at(rows - 2, 0)));
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> hull;
  cv::convexHull(poly, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  return mask;
}

// Smallest distance from each corner to its grid neighbours.
std::vector<float> localSquareSize(const std::vector<cv::Point2f>& c, int cols, int rows) {
  std::vector<float> s(c.size(), 1e9f);
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      const std::size_t i = std::size_t(r) * cols + k;
      auto upd = [&](int rr, int kk) {
        if (rr < 0 || kk < 0 || rr >= rows || kk >= cols) return;
        const cv::Point2f d = c[i] - c[std::size_t(rr) * cols + kk];
        s[i] = std::min(s[i], std::sqrt(d.dot(d)));
      };
      upd(r - 1, k);
      upd(r + 1, k);
      upd(r, k - 1);
      upd(r, k + 1);
    }
  return s;
}

}  // namespace

ChessboardDetection ChessboardDetector::detect(const GrayImage& image) const {
  ChessboardDetection det;
  if (image.empty() || image.width < 16 || image.height < 16) return det;
  const cv::Size pattern(board_.cols, board_.rows);
  const cv::Mat m16 = toMat16(image);

  double lo, hi;
  percentileRange(m16, cv::Mat(), options_.stretch_low_percentile, options_.stretch_high_percentile, lo, hi);
  const cv::Mat base = stretch(m16, lo, hi);
  cv::Mat clahe_img;
  {
    auto clahe = cv::createCLAHE(options_.clahe_clip, cv::Size(options_.clahe_tiles, options_.clahe_tiles));
    clahe->apply(base, clahe_img);
  }

  struct Stage {
    std::string name;
    cv::Mat img;
  };
  std::vector<Stage> stages{{"stretch", base}, {"clahe", clahe_img}};
  if (options_.try_inverted) {
    stages.push_back({"stretch+inv", 255 - base});
    stages.push_back({"clahe+inv", 255 - clahe_img});
  }

  std::vector<cv::Point2f> corners;
  bool found = false;
  // Histogram equalisation (NORMALIZE_IMAGE) helps a board that fills the view but hurts one in front of
  // a large uniform background, so both are tried.
  const int acc = options_.sb_accuracy ? cv::CALIB_CB_ACCURACY : 0;
  std::vector<int> flag_sets{acc, acc | cv::CALIB_CB_NORMALIZE_IMAGE};
  if (options_.try_exhaustive) {
    flag_sets.push_back(acc | cv::CALIB_CB_EXHAUSTIVE);
    flag_sets.push_back(acc | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_NORMALIZE_IMAGE);
  }
  std::vector<double> scales{1.0};
  if (options_.search_scale > 0.2 && options_.search_scale < 1.0) scales.insert(scales.begin(), options_.search_scale);
  bool scaled_search = false;
  for (std::size_t fi = 0; fi < flag_sets.size() && !found; fi += 2) {
    for (double scale : scales) {
      for (const auto& st : stages) {
        cv::Mat img = st.img;
        if (scale != 1.0) cv::resize(st.img, img, cv::Size(), scale, scale, cv::INTER_AREA);
        for (std::size_t k = fi; k < std::min(fi + 2, flag_sets.size()) && !found; ++k) {
          corners.clear();
          const int flags = flag_sets[k];
          if (cv::findChessboardCornersSB(img, pattern, corners, flags) &&
              int(corners.size()) == board_.cornerCount()) {
            found = true;
            det.method = st.name + ((flags & cv::CALIB_CB_NORMALIZE_IMAGE) ? "+eq" : "") +
                         ((flags & cv::CALIB_CB_EXHAUSTIVE) ? "+exhaustive" : "") + (scale != 1.0 ? "+scaled" : "");
            if (scale != 1.0) {
              scaled_search = true;
              for (auto& c : corners) c = (c + cv::Point2f(0.5f, 0.5f)) * float(1.0 / scale) - cv::Point2f(0.5f, 0.5f);
            }
          }
        }
        if (found) break;
      }
      if (found) break;
    }
  }
  if (!found) return det;

  // Re-fit the stretch to the counts under the board: the background no longer wastes grey levels.
  const cv::Mat mask = boardMask(corners, board_.cols, board_.rows, m16.size());
  double blo, bhi;
  percentileRange(m16, mask, 0.5, 99.5, blo, bhi);
  det.stretch_low = blo;
  det.stretch_high = bhi;
  cv::Mat fitted = stretch(m16, blo, bhi);

  if (options_.refine_subpixel) {
    const std::vector<float> sq = localSquareSize(corners, board_.cols, board_.rows);
    float min_sq = *std::min_element(sq.begin(), sq.end());
    const int half = std::clamp(int(std::lround(0.3 * min_sq)), 2, 11);
    std::vector<cv::Point2f> refined = corners;
    cv::cornerSubPix(fitted, refined, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.005));
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const cv::Point2f d = refined[i] - corners[i];
      // A corner found at reduced scale is only approximate: allow a larger move.
      const double max_shift = options_.max_subpixel_shift_fraction * sq[i] + (scaled_search ? 1.5 : 0.0);
      if (std::sqrt(d.dot(d)) <= max_shift) corners[i] = refined[i];
    }
  }

  // OpenCV refuses (and logs) for small squares; the estimate is only a quality hint.
  const std::vector<float> sq_final = localSquareSize(corners, board_.cols, board_.rows);
  if (*std::min_element(sq_final.begin(), sq_final.end()) >= 16.f)
    det.sharpness = cv::estimateChessboardSharpness(fitted, pattern, corners)[0];
  det.found = true;
  det.corners.reserve(corners.size());
  for (const auto& p : corners) det.corners.emplace_back(p.x, p.y);
  return det;
}

}  // namespace thermomap
