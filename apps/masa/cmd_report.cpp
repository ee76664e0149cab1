// masa report RUN_DIR [--scene DIR]: HTML report + PNG figures of an offline run.
#include <cstdio>

#include "command_registry.hpp"
#include "masa/report/run_report.hpp"

namespace {

std::function<int()> add_report(CLI::App& app) {
  auto req = std::make_shared<masa::report::ReportRequest>();
  auto scene = std::make_shared<std::string>();
  app.add_option("run_dir", req->run_dir, "a directory written by `masa run`")->required();
  app.add_option("--scene", *scene, "scene directory with truth.json (default: the input's folder when it has one)");
  app.add_flag("!--no-png", req->png, "skip the PNG figures");
  return [=] {
    if (!scene->empty()) req->scene_dir = *scene;
    const auto r = masa::report::write_report(*req);
    for (const auto& n : r.notices) std::fprintf(stderr, "masa report: notice: %s\n", n.c_str());
    std::printf("report: %s (%d charts, %zu PNG figures)\n", r.html.string().c_str(), r.charts, r.figures.size());
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("report", "HTML report and PNG figures of a run directory", add_report)
