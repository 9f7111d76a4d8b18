// The summary's unit table (io/summary.hpp): a quantity set in SI is written under its
// name with the unit's suffix, divided by the unit's SI value; unknown and non-finite
// values are null, never NaN.
#include "core/constants.hpp"
#include "io/summary.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <optional>

using namespace hfdem;

TEST(Summary, AQuantityIsWrittenInTheUnitItsKeyNames) {
    Summary s;
    s.quantity("breakdown_pressure", 23.3e6, unit::mpa);
    s.quantity("total_crack_length", 0.1634, unit::mm);
    s.quantity("saturated_area", 117e-6, unit::mm2);
    s.quantity("pressurizing_rate", 1e9, unit::mpa_per_s);
    s.quantity("young_modulus", 67.3e9, unit::gpa);
    s.quantity("time_step", 1.44e-8, unit::second);
    s.quantity("tensile", 93.1, unit::percent);
    const auto& j = s.json();
    // The division by the unit's SI value, exactly as a hand conversion would do it.
    EXPECT_EQ(j["breakdown_pressure_mpa"].get<double>(), 23.3e6 / mpa);
    EXPECT_EQ(j["total_crack_length_mm"].get<double>(), 0.1634 / mm);
    EXPECT_EQ(j["saturated_area_mm2"].get<double>(), 117e-6 / (mm * mm));
    EXPECT_EQ(j["pressurizing_rate_mpa_s"].get<double>(), 1e9 / mpa);
    EXPECT_EQ(j["young_modulus_gpa"].get<double>(), 67.3e9 / gpa);
    EXPECT_EQ(j["time_step_s"].get<double>(), 1.44e-8);
    EXPECT_EQ(j["tensile_percent"].get<double>(), 93.1);
}

TEST(Summary, UnknownAndNonFiniteValuesAreNull) {
    Summary s;
    s.quantity("crack_initiation_pressure", std::optional<double>{}, unit::mpa);
    s.quantity("kirsch_rms_error", std::numeric_limits<double>::quiet_NaN(), unit::mpa);
    s.quantity("peak", std::numeric_limits<double>::infinity(), unit::mpa);
    s.quantity("known", std::optional<double>(2e6), unit::mpa);
    const auto& j = s.json();
    EXPECT_TRUE(j["crack_initiation_pressure_mpa"].is_null());
    EXPECT_TRUE(j["kirsch_rms_error_mpa"].is_null());
    EXPECT_TRUE(j["peak_mpa"].is_null());
    EXPECT_EQ(j["known_mpa"].get<double>(), 2.0);
}

TEST(Summary, KeysKeepTheOrderTheyWereSetIn) {
    Summary s;
    s.value("scenario", "hydrofrac");
    s.quantity("b", 1.0, unit::second);
    s.value("a", 3);
    std::string keys;
    for (const auto& [key, value] : s.json().items())
        keys += key + ",";
    EXPECT_EQ(keys, "scenario,b_s,a,");
}
