// Small UCS and Brazilian tests: they must load to a peak, drop after it, and report
// consistent figures. Mass scaling keeps them at a few seconds.
#include "../support/scratch_directory.hpp"
#include "../support/vtk_reader.hpp"
#include "core/constants.hpp"
#include "io/case_config.hpp"
#include "scenarios/platen_test.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>

using namespace hfdem;

namespace {
CaseConfig small_case(ScenarioKind kind) {
    CaseConfig c;
    c.scenario = kind;
    c.source_file = "test";
    if (kind == ScenarioKind::ucs) {
        c.packing.shape.outline = SpecimenShape::Outline::rectangle;
        c.packing.shape.width = 10e-3;
        c.packing.shape.height = 20e-3;
    } else {
        c.packing.shape.outline = SpecimenShape::Outline::disc;
        c.packing.shape.diameter = 14e-3;
    }
    c.packing.radius_min = 0.5e-3;
    c.packing.radius_max = 1.0e-3;
    c.packing.seed = 3;
    c.rock.young_modulus = 84e9;
    c.rock.stiffness_ratio = 0.7;
    c.rock.tensile_strength = 21e6;
    c.rock.shear_strength = 249e6;
    c.time.density_scaling = 100.0;
    c.loading.strain_rate = 2.0;
    c.output.interval_steps = 100;
    return c;
}

// One thread, no progress lines, nothing written.
RunOptions quiet_single_thread() {
    RunOptions options;
    options.threads = 1;
    options.quiet = true;
    return options;
}
} // namespace

TEST(PlatenScenarios, UcsReachesPeakThenDrops) {
    const CaseConfig config = small_case(ScenarioKind::ucs);
    const PlatenTestRun run = run_platen_test(config, quiet_single_thread());
    ASSERT_GT(run.samples.size(), 10u);
    const double peak = run.samples[run.peak_index].axial_stress;
    EXPECT_GT(peak, 20e6);   // a bonded rock, not loose sand
    EXPECT_LT(peak, 2000e6); // and not a numerical blow-up
    // Post-peak drop: the run stopped below 0.7 x peak after the peak.
    EXPECT_LT(run.samples.back().axial_stress, config.loading.stop_fraction_of_peak * peak);
    EXPECT_GT(run.samples.size(), run.peak_index + 1);
    EXPECT_GT(run.samples.back().cracks_tensile + run.samples.back().cracks_shear, 0);
    const ElasticFit fit = fit_elastic(run.samples, run.peak_index, 0.1, 0.5);
    ASSERT_TRUE(fit.valid);
    EXPECT_GT(fit.young_modulus, 5e9);
    EXPECT_LT(fit.young_modulus, 200e9);
    // No bound on nu here: five particles across, the edge-chain gauge is too coarse
    // for a lateral strain (docs/validation.md gives nu of the calibration specimens).
}

TEST(PlatenScenarios, BrazilianReachesPeakThenDrops) {
    const CaseConfig config = small_case(ScenarioKind::brazilian);
    const ScenarioResult result = run_brazilian(config, quiet_single_thread());
    const double sigma_t = result.summary["tensile_strength_mpa"].get<double>();
    EXPECT_GT(sigma_t, 1.0);
    EXPECT_LT(sigma_t, 200.0);
    // sigma_t = 2 F / (pi d t) with the peak force the summary reports.
    const double force = result.summary["peak_platen_force_n"].get<double>();
    EXPECT_NEAR(sigma_t, 2.0 * force / (pi * 14e-3 * 1.0) / 1e6, 1e-9 * sigma_t);
    EXPECT_EQ(result.summary["stop_reason"].get<std::string>().rfind("stress fell", 0), 0u);
}

TEST(PlatenScenarios, ElasticFitOfALinearCurveIsExact) {
    // A synthetic linear branch sigma = E eps, lateral = nu eps, then a drop.
    std::vector<PlatenSample> samples;
    for (int k = 0; k <= 100; ++k) {
        PlatenSample s;
        s.axial_strain = 1e-5 * k;
        s.axial_stress = 70e9 * s.axial_strain;
        s.lateral_strain = 0.25 * s.axial_strain;
        // The gauge region strains less than the platens' closure (no platen contacts)
        // and widens by another ratio.
        s.gauge_axial_strain = 0.9 * s.axial_strain;
        s.gauge_lateral_strain = 0.2 * s.gauge_axial_strain;
        samples.push_back(s);
    }
    samples.push_back({});
    const ElasticFit fit = fit_elastic(samples, 100, 0.1, 0.5);
    ASSERT_TRUE(fit.valid);
    EXPECT_NEAR(fit.young_modulus, 70e9, 1e-6 * 70e9);
    EXPECT_NEAR(fit.poisson_ratio, 0.25, 1e-9);
    ASSERT_TRUE(fit.gauge_valid);
    EXPECT_NEAR(fit.gauge_young_modulus, 70e9 / 0.9, 1e-6 * 70e9);
    EXPECT_NEAR(fit.gauge_poisson_ratio, 0.2, 1e-9);
}

// A UCS run writes its snapshots at the peak and at the end, listed in snapshots.pvd, and
// reports the gauge region's E and nu beside the platen/edge ones.
TEST(PlatenScenarios, UcsWritesPeakAndFinalSnapshots) {
    const CaseConfig config = small_case(ScenarioKind::ucs);
    RunOptions options = quiet_single_thread();
    const std::filesystem::path out = hfdem::test::scratch_directory("PlatenScenarios", "ucs");
    options.output_dir = out;
    const ScenarioResult result = run_ucs(config, options);
    write_scenario_result(out, result);

    ASSERT_EQ(result.snapshots.size(), 2u);
    EXPECT_EQ(result.snapshots[0].label, "peak");
    EXPECT_EQ(result.snapshots[1].label, "final");
    const double peak_strain = result.summary["peak_axial_strain"].get<double>();
    const double final_strain = result.summary["final_axial_strain"].get<double>();
    ASSERT_GT(final_strain, peak_strain);
    EXPECT_LT(result.snapshots[0].step, result.snapshots[1].step);
    EXPECT_DOUBLE_EQ(result.snapshots[1].time, result.summary["simulated_time_s"].get<double>());
    // The platen's travel gives the peak's time: strain = rate x time at a constant rate.
    EXPECT_NEAR(result.snapshots[0].time / result.snapshots[1].time, peak_strain / final_strain,
                1e-9);

    const auto entries = hfdem::test::read_pvd(out / "snapshots.pvd");
    const auto datasets = hfdem::test::read_pvd_datasets(out / "snapshots.pvd");
    ASSERT_EQ(datasets.size(), entries.size());
    int peak_files = 0, final_files = 0;
    for (std::size_t e = 0; e < entries.size(); ++e) {
        EXPECT_TRUE(std::filesystem::exists(out / entries[e].file)) << entries[e].file;
        const bool peak = entries[e].file.rfind("snapshots/peak_", 0) == 0;
        (peak ? peak_files : final_files)++;
        EXPECT_DOUBLE_EQ(entries[e].timestep, result.snapshots[peak ? 0 : 1].time);
        if (entries[e].file.find("_particles.vtp") != std::string::npos) {
            EXPECT_EQ(datasets[e].number_of_points, result.summary["particles"].get<std::size_t>());
        }
    }
    // particles, bonds and cracks at both (the test breaks bonds before the peak).
    EXPECT_EQ(peak_files, 3);
    EXPECT_EQ(final_files, 3);

    // The gauge region's readings are there (the analytic check of the gauge is the unit
    // tier's StrainGauge; the few particles of a cracking 10 x 20 mm specimen give no
    // meaningful nu, see docs/validation.md for the calibration specimens').
    EXPECT_GT(result.summary["gauge_region_particles"].get<int>(), 10);
    ASSERT_TRUE(result.summary["specimen_poisson_ratio_gauge"].is_number());
    EXPECT_TRUE(std::isfinite(result.summary["specimen_poisson_ratio_gauge"].get<double>()));
    EXPECT_GT(result.summary["specimen_young_modulus_gauge_gpa"].get<double>(), 5.0);
    EXPECT_LT(result.summary["specimen_young_modulus_gauge_gpa"].get<double>(), 200.0);
}
