#include "scenarios/run_case.hpp"

#include "core/stop_signal.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/run_scenario.hpp"

namespace hfdem {

ScenarioResult run_case_into_directory(const CaseConfig& config, const CaseRunRequest& request) {
    validate_case_with_specimen(config); // before anything is written
    prepare_output_directory(request.out_dir, request.mode);
    const StopSignalScope signals;
    RunOptions options;
    options.threads = request.threads;
    options.quiet = request.quiet;
    options.checkpoint_file = request.out_dir / checkpoint_file_name;
    options.resume = request.mode == OutputMode::resume;
    options.stop_signal = requested_stop_signal;
    options.output_dir = request.out_dir;
    options.vtk_encoding = request.vtk_encoding;
    options.progress = request.progress;
    ScenarioResult result = run_scenario(config, options);
    result.summary["case_file"] = request.case_label;
    write_scenario_result(request.out_dir, result);
    return result;
}

} // namespace hfdem
