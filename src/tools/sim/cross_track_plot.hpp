// Internal: the picture of a simulated drive's cross-track error.
#pragma once

#include <string>
#include <vector>

namespace agronav {

// Cross-track error (cm) against the distance along the rows (m), with the
// lane's free half width as dashed limits; a PNG written atomically.
void WriteCrossTrackPlot(const std::vector<double>& distance_m, const std::vector<double>& error_m, double limit_m,
                         const std::string& png);

}  // namespace agronav
