#include <cstdio>
#include <optional>

#include <fmt/format.h>

#include "agronav/threading.hpp"
#include "agronav/tools/simulation.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

// Flags not given stay empty and leave the config's value standing.
struct SimFlags {
  std::string output;
  std::string config;
  std::optional<std::uint32_t> seed;
  std::optional<double> length_m;
  std::optional<int> hazards;
  std::optional<double> fps;
  std::string method, model, line_kind;
  bool no_video = false;
  int threads = 0;
};

int Sim(const SimFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  SimOptions o = flags.config.empty() ? SimOptions{} : LoadSimOptions(flags.config);
  if (!flags.output.empty()) o.output_dir = flags.output;
  if (flags.seed) o.seed = *flags.seed;
  if (flags.length_m) o.length_m = *flags.length_m;
  if (flags.hazards) o.hazards = *flags.hazards;
  if (flags.fps) o.fps = *flags.fps;
  if (!flags.method.empty()) o.navigator.pipeline.method = ParseMethod(flags.method);
  if (!flags.model.empty()) o.navigator.pipeline.model = flags.model;
  if (!flags.line_kind.empty()) o.navigator.pipeline.line_kind = flags.line_kind;
  if (flags.no_video) o.write_video = false;
  std::fprintf(stderr, "agronav sim: seed %u, %.0f m of rows, %d hazards, %.0f fps, method %s, %d threads -> %s\n",
               o.seed, o.length_m, o.hazards, o.fps, ToString(o.navigator.pipeline.method).c_str(), threads,
               o.output_dir.c_str());
  const SimSummary s = RunSimulation(o);
  std::printf("%s\n", fmt::format("distance {:.1f} m; cross-track mean {:.1f} cm, p95 {:.1f} cm, max {:.1f} cm; heading "
                                  "mean {:.2f} deg, p95 {:.2f} deg; {} departures, {} false stops; hazards {} of {} "
                                  "stopped for, max delay {:.2f} s",
                                  s.distance_m, 100 * s.cross_track_m.mean, 100 * s.cross_track_m.p95,
                                  100 * s.cross_track_m.max, s.heading_deg.mean, s.heading_deg.p95, s.departures,
                                  s.false_stops, s.hazards_stopped, s.hazards_total, s.hazards_max_delay_s)
                          .c_str());
  std::printf("written: %s/summary.json, results.jsonl, cross_track.png%s\n", o.output_dir.c_str(),
              o.write_video ? ", sim.mp4" : "");
  return 0;
}

}  // namespace

void AddSimCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<SimFlags>();
  CLI::App* sim = app.add_subcommand(
      "sim", "Closed-loop drive down a synthetic field: the navigator steers a simulated vehicle (summary.json)");
  sim->add_option("-o,--output", flags->output, "Output directory. Default: the config's, else agronav-sim");
  sim->add_option("-c,--config", flags->config, "YAML simulation options (see configs/sim.yaml)")
      ->check(CLI::ExistingFile);
  sim->add_option("--seed", flags->seed, "The field, its hazards and the start (default: the config's, else 1)");
  sim->add_option("--length", flags->length_m, "Metres of rows before the headland (default: the config's, else 100)")
      ->check(CLI::Range(5.0, 5000.0));
  sim->add_option("--hazards", flags->hazards, "People and tractors entering the lane (default: the config's, else 2)")
      ->check(CLI::Range(0, 100));
  sim->add_option("--fps", flags->fps, "Camera frames per second (default: the config's, else 10)")
      ->check(CLI::Range(5.0, 60.0));
  AddMethodFlags(*sim, flags->method, flags->model, flags->line_kind);
  sim->add_flag("--no-video", flags->no_video, "Do not write sim.mp4");
  AddThreadsFlag(*sim, flags->threads);
  sim->callback([flags, &exit_code] { exit_code = Sim(*flags); });
}

}  // namespace agronav::cli
