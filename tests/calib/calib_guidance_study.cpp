// calib_guidance_study [SEQUENCES]: over SEQUENCES simulated capture sequences (default 20), the number of
// board poses shown until the four coverage bars are full, following the next-pose hint and at random poses
// (guidance_study.h). Prints one line per sequence and a summary (also as JSON with --json).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "guidance_study.h"

int main(int argc, char** argv) {
  int n = 20;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) json = true;
    else n = std::max(1, std::atoi(argv[i]));
  }
  std::vector<int> hint, random, hint_ok, random_ok;
  for (int s = 1; s <= n; ++s) {
    hint.push_back(thermomap::test::posesToFillBars(true, std::uint64_t(s)));
    hint_ok.push_back(thermomap::test::posesToFillBars(true, std::uint64_t(s), 80, nullptr, true));
    random_ok.push_back(thermomap::test::posesToFillBars(false, std::uint64_t(s), 80, nullptr, true));
    thermomap::Coverage c;
    random.push_back(thermomap::test::posesToFillBars(false, std::uint64_t(s), 80, &c));
    if (!json)
      std::printf("sequence %2d: full bars: hint %3d poses, random %3d poses (random's bars X %.2f Y %.2f size %.2f skew "
                  "%.2f, %d views); Calibrate enabled: hint %3d, random %3d\n",
                  s, hint.back(), random.back(), c.progress[0], c.progress[1], c.progress[2], c.progress[3], c.views,
                  hint_ok.back(), random_ok.back());
  }
  auto mean = [](const std::vector<int>& v) {
    double s = 0;
    for (int x : v) s += x;
    return s / double(v.size());
  };
  auto median = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? double(v[v.size() / 2]) : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  int wins = 0;
  for (int i = 0; i < n; ++i) wins += hint[std::size_t(i)] < random[std::size_t(i)];
  int wins_ok = 0;
  for (int i = 0; i < n; ++i) wins_ok += hint_ok[std::size_t(i)] < random_ok[std::size_t(i)];
  if (json)
    std::printf("{\"sequences\": %d, \"full_bars\": {\"hint_mean\": %.2f, \"hint_median\": %.1f, \"random_mean\": %.2f, "
                "\"random_median\": %.1f, \"hint_fewer\": %d}, \"calibrate_enabled\": {\"hint_mean\": %.2f, "
                "\"hint_median\": %.1f, \"random_mean\": %.2f, \"random_median\": %.1f, \"hint_fewer\": %d}, \"cap\": 81}\n",
                n, mean(hint), median(hint), mean(random), median(random), wins, mean(hint_ok), median(hint_ok),
                mean(random_ok), median(random_ok), wins_ok);
  else
    std::printf("over %d sequences (81 = not reached in 80 poses):\n"
                "  poses to fill the X/Y/size/skew bars: hint mean %.2f (median %.1f), random mean %.2f (median %.1f); "
                "hint fewer in %d of %d\n"
                "  poses until Calibrate is enabled:     hint mean %.2f (median %.1f), random mean %.2f (median %.1f); "
                "hint fewer in %d of %d\n",
                n, mean(hint), median(hint), mean(random), median(random), wins, n, mean(hint_ok), median(hint_ok),
                mean(random_ok), median(random_ok), wins_ok, n);
  return 0;
}
