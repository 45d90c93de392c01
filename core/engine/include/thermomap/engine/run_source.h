#pragma once
// Feed a whole recorded source through a synchronous Pipeline and finish it: the loop the tests and benchmarks
// share. The CLI and the GUI keep their own loops (progress, cancel, a frame limit, a threaded pipeline).
namespace thermomap {

class Pipeline;
class SensorSource;

void runToEnd(SensorSource& source, Pipeline& pipeline);

}  // namespace thermomap
