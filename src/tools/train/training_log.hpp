// Internal: the training log as CSV and as a picture of the curves.
#pragma once

#include <string>
#include <vector>

namespace agronav {

struct TrainingLogRow {
  int iteration = 0;
  std::string stage;
  double loss = 0;
  double lr = 0;
  double images_per_second = 0;
  double validation = -1;  // the validation metric, or < 0 where not measured
};

// Writes `csv` (header + rows) and `png`: loss (left axis) and validation
// metric (right axis, 0..1) against iterations. Both atomically.
void WriteTrainingLog(const std::vector<TrainingLogRow>& rows, const std::string& metric_name, const std::string& csv,
                      const std::string& png);

// Reads back a CSV written by WriteTrainingLog (to continue it on resume);
// a missing file gives no rows.
std::vector<TrainingLogRow> ReadTrainingLog(const std::string& csv);

}  // namespace agronav
