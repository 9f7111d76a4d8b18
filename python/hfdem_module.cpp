// The Python module's C++ part, `hfdem._hfdem` (docs/python.md): thin wrappers of the
// library, no physics and no file formats of its own. The package's Python side
// (python/hfdem/__init__.py) turns these into load_case, Case, run, Result and sweep.

#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "hfdem/version.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/case_values.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/case_batch.hpp"
#include "scenarios/case_sweep.hpp"
#include "scenarios/platen_test.hpp"
#include "scenarios/run_case.hpp"
#include "scenarios/snapshot.hpp"
#include "scenarios/specimen_setup.hpp"

#include <cstddef>
#include <filesystem>
#include <memory>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using Overrides = std::vector<std::pair<std::string, std::string>>;

// A validated case and where it came from: a file (path) or TOML text, and the
// overrides over it (key, TOML value text), so that with_overrides loads it again.
struct Case {
    std::string path; // empty for a case from text
    std::string text;
    std::string label; // the file name in messages
    Overrides overrides;
    hfdem::CaseConfig config;
};

std::vector<hfdem::CaseOverride> as_overrides(const Overrides& pairs) {
    std::vector<hfdem::CaseOverride> out;
    for (const auto& [key, value] : pairs)
        out.push_back({key, value});
    return out;
}

Case load(std::string path, std::string text, std::string label, Overrides overrides) {
    Case c{std::move(path), std::move(text), std::move(label), std::move(overrides), {}};
    c.config = c.path.empty() ? hfdem::parse_case_text(c.text, c.label, as_overrides(c.overrides))
                              : hfdem::load_case_file(c.path, as_overrides(c.overrides));
    return c;
}

py::object as_python(const hfdem::CaseValue& value) {
    return std::visit([](const auto& v) -> py::object { return py::cast(v); }, value);
}

py::object entry(const Case& c, const std::string& key) {
    for (const hfdem::CaseEntry& e : hfdem::case_entries(c.config))
        if (e.path == key)
            return as_python(e.value);
    throw py::key_error("no key '" + key +
                        "' in this case (unknown, or not applicable to it, as "
                        "specimen.diameter_mm of a rectangle; keys() lists them)");
}

// The status as the callback's dict: SI values, None for what the scenario does not
// report.
py::dict status_dict(const hfdem::ProgressStatus& s) {
    const auto optional = [](const auto& v) { return v ? py::cast(*v) : py::none(); };
    return py::dict(
        py::arg("phase") = s.phase, py::arg("step") = s.step, py::arg("time_s") = s.time,
        py::arg("borehole_pressure_pa") = optional(s.borehole_pressure),
        py::arg("peak_pressure_pa") = optional(s.peak_pressure),
        py::arg("cracks_tensile") = optional(s.cracks_tensile),
        py::arg("cracks_shear") = optional(s.cracks_shear),
        py::arg("steps_per_s") = s.steps_per_second, py::arg("eta_s") = optional(s.eta_seconds),
        py::arg("eta_is_bound") = s.eta_is_bound);
}

std::pair<std::string, int> run(const Case& c, const std::string& out, int threads, bool overwrite,
                                bool resume, bool quiet, bool ascii_vtk, py::object progress) {
    hfdem::CaseRunRequest request;
    request.vtk_encoding = ascii_vtk ? hfdem::VtkEncoding::ascii : hfdem::VtkEncoding::binary;
    request.out_dir = out;
    request.threads = threads;
    request.quiet = quiet;
    request.mode = hfdem::output_mode(resume, overwrite);
    request.case_label = c.path.empty() ? c.label : c.path;
    if (!progress.is_none()) {
        // Called from the run with the GIL released: take it for the call. An exception
        // in the callback is reported and the callback dropped; the run goes on.
        auto failed = std::make_shared<bool>(false);
        request.progress = [progress, failed](const hfdem::ProgressStatus& s) {
            if (*failed)
                return;
            py::gil_scoped_acquire locked;
            try {
                progress(status_dict(s));
            } catch (py::error_already_set& e) {
                *failed = true;
                py::print("hfdem.run: the progress callback raised", e.what(),
                          "; it is not called again",
                          py::arg("file") = py::module_::import("sys").attr("stderr"));
            }
        };
    }
    hfdem::ScenarioResult result;
    {
        py::gil_scoped_release unlocked; // the run takes minutes; other Python threads go on
        result = hfdem::run_case_into_directory(c.config, request);
    }
    return {result.summary.dump(), result.stop_signal};
}

// The sweep of hfdem sweep: the base case written as OUT/base.toml (resolved), the
// cases in OUT/cases, the batch, the table. Returns the batch's signal (0: ran to its end)
// and the number of failed cases.
std::pair<int, int>
sweep(const Case& base, const std::string& name,
      const std::vector<std::pair<std::string, std::vector<std::string>>>& factors,
      const std::vector<Overrides>& listed, bool one_at_a_time, const std::string& out, int jobs,
      int threads, bool quiet, bool ascii_vtk) {
    std::vector<hfdem::SweepFactor> f;
    for (const auto& [key, values] : factors)
        f.push_back({key, values});
    const std::filesystem::path dir = out;
    std::filesystem::create_directories(dir);
    const std::filesystem::path base_file = dir / (name + ".toml");
    const std::string text =
        hfdem::resolved_case_toml(base.config, "# The base case of a sweep (hfdem.sweep).\n");
    hfdem::write_file_atomically(base_file, text);
    // The factorial (or one factor at a time) of `factors`, or the cases `listed`.
    std::vector<hfdem::SweepCase> cases;
    if (listed.empty())
        cases = hfdem::sweep_cases(name, f,
                                   one_at_a_time ? hfdem::SweepDesign::one_at_a_time
                                                 : hfdem::SweepDesign::factorial);
    for (const Overrides& o : listed)
        cases.push_back(hfdem::sweep_case(name, as_overrides(o)));
    const auto batch = hfdem::write_sweep_cases(base_file, cases, dir / "cases");
    hfdem::BatchOptions options;
    options.program = HFDEM_PROGRAM;
    options.out_dir = dir;
    options.jobs = jobs;
    options.threads = threads;
    options.quiet = quiet;
    options.ascii_vtk = ascii_vtk;
    hfdem::BatchOutcome outcome;
    {
        py::gil_scoped_release unlocked;
        const hfdem::StopSignalScope signals;
        options.stop_signal = hfdem::requested_stop_signal;
        outcome = hfdem::run_case_batch(batch, options);
    }
    hfdem::write_comparison(dir, batch);
    return {outcome.stop_signal, outcome.failed};
}

// A built specimen to step from a script: the case's packing, bonds and walls (the
// walls of its scenario: the servo walls of a confined test, the platens of a UCS or
// Brazilian test), the fluid off, nothing run yet.
struct BuiltSpecimen {
    std::unique_ptr<hfdem::Simulation> simulation;
    std::uint64_t fingerprint = 0; // of its case: a checkpoint restores into the same case
    hfdem::CaseConfig config;
    std::vector<std::int32_t> borehole_ring; // known for a built specimen, not a restored one

    BuiltSpecimen() = default;
    explicit BuiltSpecimen(const Case& c)
        : fingerprint(hfdem::case_fingerprint(c.config)), config(c.config) {
        const bool platens = c.config.scenario == hfdem::ScenarioKind::ucs ||
                             c.config.scenario == hfdem::ScenarioKind::brazilian;
        hfdem::Specimen specimen = hfdem::build_specimen(
            c.config, platens ? hfdem::platen_test_walls : hfdem::confinement_walls(c.config));
        borehole_ring = hfdem::borehole_ring_particles(specimen.packing);
        simulation = std::move(specimen.simulation);
    }

    // The fluid on as the hydrofrac scenario switches it on (spec section 6: rock domains
    // at S_0, the borehole an open cavity, the sides as [fluid.boundary] says), the
    // borehole pumped at `injection_rate` m^3/s.
    void enable_fluid(double injection_rate) {
        if (simulation->fluid().enabled())
            throw std::invalid_argument("Simulation.enable_fluid: the fluid is on already");
        const hfdem::SpecimenShape& shape = config.packing.shape;
        simulation->enable_fluid(hfdem::fluid_parameters(config), borehole_ring, shape.width,
                                 shape.height);
        simulation->fluid().set_injection_rate(injection_rate);
    }

    const hfdem::FluidCoupling& fluid() const {
        if (!simulation->fluid().enabled())
            throw std::invalid_argument("the fluid is off: call enable_fluid() first");
        return simulation->fluid();
    }
};

// The section name of a Simulation's checkpoint: the engine's state only, no scenario.
constexpr const char* script_section_name = "script";

void checkpoint(const BuiltSpecimen& s, const std::string& path) {
    hfdem::Checkpoint c;
    c.case_fingerprint = s.fingerprint;
    c.hfdem_version = hfdem::version_string;
    c.simulation = s.simulation->state();
    c.scenario = {script_section_name, 1, {}};
    hfdem::write_checkpoint(path, c);
}

BuiltSpecimen restore(const Case& c, const std::string& path) {
    BuiltSpecimen s;
    s.fingerprint = hfdem::case_fingerprint(c.config);
    s.config = c.config;
    const hfdem::Checkpoint saved = hfdem::read_checkpoint(path, s.fingerprint);
    if (saved.scenario.name != script_section_name)
        throw hfdem::CheckpointError("checkpoint " + path + " refused: it holds a " +
                                     saved.scenario.name +
                                     " run's state (continue it with hfdem.run(..., "
                                     "resume=True)), not a Simulation's");
    s.simulation = std::make_unique<hfdem::Simulation>(hfdem::Particles{}, hfdem::Walls{},
                                                       hfdem::mechanics_parameters(c.config));
    const hfdem::FluidParameters fluid = hfdem::fluid_parameters(c.config);
    s.simulation->restore(saved.simulation, &fluid);
    return s;
}

// A read-only NumPy view (no copy) of `count` records of `stride` bytes from `first`,
// `columns` values of T each, kept alive by `owner` (the Python Simulation).
template <class T>
py::array view(const void* first, std::size_t count, std::size_t stride, std::size_t columns,
               py::handle owner) {
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
    std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(stride)};
    if (columns > 1) {
        shape.push_back(static_cast<py::ssize_t>(columns));
        strides.push_back(static_cast<py::ssize_t>(sizeof(T)));
    }
    py::array a(py::dtype::of<T>(), shape, strides, first, owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

template <class T> py::array column(const std::vector<T>& values, py::handle owner) {
    return view<T>(values.data(), values.size(), sizeof(T), 1, owner);
}

py::array vectors(const std::vector<hfdem::Vec2>& values, py::handle owner) {
    static_assert(sizeof(hfdem::Vec2) == 2 * sizeof(double));
    return view<double>(values.data(), values.size(), sizeof(hfdem::Vec2), 2, owner);
}

// The byte offset of a field in a bond record. Not offsetof: a Bond derives its springs
// from SpringState, so it is not standard-layout; a record's own address and its field's
// give the offset the strided view needs.
template <class T, class Owner> std::size_t bond_field_offset(T Owner::*field) {
    static const hfdem::Bond probe{};
    return static_cast<std::size_t>(reinterpret_cast<const unsigned char*>(&(probe.*field)) -
                                    reinterpret_cast<const unsigned char*>(&probe));
}

template <class T>
py::array bond_field(const hfdem::Bonds& bonds, std::size_t offset, std::size_t columns,
                     py::handle owner) {
    const auto* first = reinterpret_cast<const unsigned char*>(bonds.data()) + offset;
    return view<T>(first, bonds.size(), sizeof(hfdem::Bond), columns, owner);
}

} // namespace

PYBIND11_MODULE(_hfdem, m) {
    m.doc() = "hfdem's C++ library (use the hfdem package, not this module)";
    py::register_exception<hfdem::InputError>(m, "InputError", PyExc_ValueError);
    py::register_exception<hfdem::CheckpointError>(m, "CheckpointError", PyExc_RuntimeError);
    py::register_exception<hfdem::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
    py::register_exception<hfdem::BatchError>(m, "BatchError", PyExc_ValueError);

    py::class_<Case>(m, "Case")
        .def_static("_load", &load, py::arg("path"), py::arg("text"), py::arg("label"),
                    py::arg("overrides"))
        .def("__getitem__", &entry)
        .def("keys",
             [](const Case& c) {
                 std::vector<std::string> keys;
                 for (const hfdem::CaseEntry& e : hfdem::case_entries(c.config))
                     keys.push_back(e.path);
                 return keys;
             })
        .def("to_toml",
             [](const Case& c) {
                 return hfdem::resolved_case_toml(c.config, "# A resolved case (hfdem).\n");
             })
        .def("_with_overrides",
             [](const Case& c, const Overrides& more) {
                 Overrides all = c.overrides;
                 all.insert(all.end(), more.begin(), more.end());
                 return load(c.path, c.text, c.label, all);
             })
        .def_property_readonly("path", [](const Case& c) { return c.path; })
        .def_property_readonly("overrides", [](const Case& c) { return c.overrides; })
        .def_property_readonly("fingerprint",
                               [](const Case& c) { return hfdem::case_fingerprint(c.config); })
        .def_property_readonly("scenario", [](const Case& c) {
            return std::string(hfdem::scenario_name(c.config.scenario));
        });
    using hfdem::Bond;
    py::class_<BuiltSpecimen>(m, "Simulation")
        .def(py::init<const Case&>(), py::arg("case"))
        .def(
            "step",
            [](BuiltSpecimen& s, std::int64_t n) {
                py::gil_scoped_release unlocked;
                for (std::int64_t k = 0; k < n; ++k)
                    s.simulation->step();
            },
            py::arg("n") = 1)
        .def_property_readonly("time_s",
                               [](const BuiltSpecimen& s) { return s.simulation->time(); })
        .def_property_readonly("step_count",
                               [](const BuiltSpecimen& s) { return s.simulation->step_count(); })
        .def_property_readonly("time_step_s",
                               [](const BuiltSpecimen& s) { return s.simulation->time_step(); })
        .def("kinetic_energy",
             [](const BuiltSpecimen& s) { return s.simulation->kinetic_energy(); })
        .def_property_readonly("positions",
                               [](py::object self) {
                                   const auto& s = self.cast<const BuiltSpecimen&>();
                                   return vectors(s.simulation->particles().position, self);
                               })
        .def_property_readonly("velocities",
                               [](py::object self) {
                                   const auto& s = self.cast<const BuiltSpecimen&>();
                                   return vectors(s.simulation->particles().velocity, self);
                               })
        .def_property_readonly("forces",
                               [](py::object self) {
                                   const auto& s = self.cast<const BuiltSpecimen&>();
                                   return vectors(s.simulation->particles().force, self);
                               })
        .def_property_readonly("radii",
                               [](py::object self) {
                                   const auto& s = self.cast<const BuiltSpecimen&>();
                                   return column(s.simulation->particles().radius, self);
                               })
        .def_property_readonly("masses",
                               [](py::object self) {
                                   const auto& s = self.cast<const BuiltSpecimen&>();
                                   return column(s.simulation->particles().mass, self);
                               })
        .def_property_readonly(
            "bond_pairs",
            [](py::object self) {
                const auto& b = self.cast<const BuiltSpecimen&>().simulation->bonds();
                return bond_field<std::int32_t>(b, bond_field_offset(&Bond::i), 2, self);
            })
        .def_property_readonly(
            "bond_intact",
            [](py::object self) {
                const auto& b = self.cast<const BuiltSpecimen&>().simulation->bonds();
                return bond_field<bool>(b, bond_field_offset(&Bond::intact), 1, self);
            })
        .def_property_readonly(
            "bond_normal_forces",
            [](py::object self) {
                const auto& b = self.cast<const BuiltSpecimen&>().simulation->bonds();
                return bond_field<double>(b, bond_field_offset(&Bond::normal_force), 1, self);
            })
        .def_property_readonly(
            "bond_shear_forces",
            [](py::object self) {
                const auto& b = self.cast<const BuiltSpecimen&>().simulation->bonds();
                return bond_field<double>(b, bond_field_offset(&Bond::shear_force), 1, self);
            })
        .def("enable_fluid", &BuiltSpecimen::enable_fluid, py::arg("injection_rate_m3_s") = 0.0)
        .def(
            "set_injection_rate",
            [](BuiltSpecimen& s, double rate) {
                s.fluid(); // the fluid must be on
                s.simulation->fluid().set_injection_rate(rate);
            },
            py::arg("injection_rate_m3_s"))
        .def_property_readonly(
            "borehole_volume_m3",
            [](const BuiltSpecimen& s) {
                const auto& f = s.fluid();
                return f.inventory().apparent_volume[static_cast<std::size_t>(f.borehole_domain())];
            })
        .def_property_readonly("borehole_pressure_pa",
                               [](const BuiltSpecimen& s) { return s.fluid().borehole_pressure(); })
        // Copies: the domains change with the network (a broken bond merges two).
        .def("domain_pressures",
             [](const BuiltSpecimen& s) {
                 const auto& p = s.fluid().inventory().pressure;
                 return py::array_t<double>(static_cast<py::ssize_t>(p.size()), p.data());
             })
        .def("domain_saturations",
             [](const BuiltSpecimen& s) {
                 const hfdem::DomainInventory& inv = s.fluid().inventory();
                 py::array_t<double> out(static_cast<py::ssize_t>(inv.size()));
                 auto w = out.mutable_unchecked<1>();
                 for (std::size_t d = 0; d < inv.size(); ++d)
                     w(static_cast<py::ssize_t>(d)) = inv.saturation(d);
                 return out;
             })
        .def("checkpoint", &checkpoint, py::arg("path"))
        .def_static("restore", &restore, py::arg("case"), py::arg("path"))
        .def(
            "snapshot",
            [](const BuiltSpecimen& s, const std::string& dir, const std::string& label,
               bool ascii_vtk) {
                const auto entry = hfdem::write_snapshot_files(
                    dir, hfdem::take_snapshot(*s.simulation, label, s.simulation->time()),
                    ascii_vtk ? hfdem::VtkEncoding::ascii : hfdem::VtkEncoding::binary);
                hfdem::write_snapshot_series(dir, {entry});
            },
            py::arg("dir"), py::arg("label") = "snapshot", py::arg("ascii_vtk") = false)
        .def("cracks", [](const BuiltSpecimen& s) {
            py::list out;
            for (const hfdem::Crack& c : s.simulation->cracks())
                out.append(py::dict(py::arg("step") = c.step, py::arg("time_s") = c.time,
                                    py::arg("x_m") = c.position.x, py::arg("y_m") = c.position.y,
                                    py::arg("length_m") = c.length,
                                    py::arg("mode") =
                                        c.mode == hfdem::CrackMode::tensile ? "tensile" : "shear",
                                    py::arg("energy_j") = c.energy, py::arg("bond") = c.bond));
            return out;
        });
    m.def("_run", &run, py::arg("case"), py::arg("out"), py::arg("threads"), py::arg("overwrite"),
          py::arg("resume"), py::arg("quiet"), py::arg("ascii_vtk"), py::arg("progress"));
    m.def("_sweep", &sweep, py::arg("case"), py::arg("name"), py::arg("factors"), py::arg("listed"),
          py::arg("one_at_a_time"), py::arg("out"), py::arg("jobs"), py::arg("threads"),
          py::arg("quiet"), py::arg("ascii_vtk"));
    m.attr("program") = HFDEM_PROGRAM;
    m.attr("version") = hfdem::version_string;
}
