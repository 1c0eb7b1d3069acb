// process_* metrics as the Prometheus client libraries export them, read from /proc.
#ifndef LOSAE_COMMON_RUNTIME_PROCESS_COLLECTOR_H_
#define LOSAE_COMMON_RUNTIME_PROCESS_COLLECTOR_H_

#include <vector>

#include "prometheus/collectable.h"
#include "prometheus/metric_family.h"

namespace losae::runtime {

class ProcessCollector : public prometheus::Collectable {
 public:
  ProcessCollector();
  std::vector<prometheus::MetricFamily> Collect() const override;

 private:
  double start_time_seconds_;
};

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_PROCESS_COLLECTOR_H_
