#pragma once
// The Gaussian priors the tracker puts on a frame's pose: what a 16-beam LiDAR observes (its horizontal
// marginal), what it does not (a hold on height, pitch and roll), and their product as the aligner's prior.
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/tracking/direct_aligner.h"

namespace thermomap::tracking_detail {

Mat6 horizontalMarginal(const Mat6& H_cam, const SE3& T_cam_lidar);
Mat6 nonHorizontalHold(const SE3& T_cam_lidar, double sigma_t, double sigma_r);

// A Gaussian prior on the aligner's unknown X: e = log(X center^-1), cost e^T info e.
struct GaussPrior {
  SE3 center;
  Mat6 info;
};

// Several priors as one (their product), linearised about the first centre.
void setPrior(AlignmentParams& a, const std::vector<GaussPrior>& priors);

// CPU time of the calling thread (ms): what one frame costs on one core, whatever else shares the machine.
double threadCpuMs();

}  // namespace thermomap::tracking_detail
