#include "thermomap/engine/run_source.h"

#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/sensor_source.h"

namespace thermomap {

void runToEnd(SensorSource& source, Pipeline& pipeline) {
  SensorItem item;
  while (source.next(item)) {
    if (item.frame) pipeline.pushFrame(item.frame);
    else pipeline.pushScan(item.scan);
  }
  pipeline.finish();
}

}  // namespace thermomap
