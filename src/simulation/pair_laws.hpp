#pragma once

// The pair laws as the engine runs them through the pair loop (mechanics/pair_loop.hpp):
// the bond law with its strength test (sections 2 and 3), a broken bond as the pair's
// frictional contact, and the unbonded contact (section 4). The laws themselves are in
// mechanics/ (bond_law, contact_law); the strength test is fracture's (E8-E10). These
// types only bind their parameters for one step.

#include "fracture/crack.hpp"
#include "mechanics/bond_law.hpp"
#include "mechanics/contact_law.hpp"
#include "mechanics/pair_loop.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"

namespace hfdem {

struct BondPairLaw {
    using Record = Bond;
    static constexpr bool skips_separated = false; // a bond pulls however far apart
    BondStrength strength;
    double thickness = 0.0; // t, for the bond's cross-section (E3)
    double friction = 0.0;  // mu of the broken pair's contact
    double dt = 0.0;

    PairOutcome evaluate(Bond& bond, const PairKinematics& kin, double radius_i, double radius_j,
                         DashpotLink* deferred) const {
        if (!bond.intact) // the broken bond's frictional contact of the same pair
            return {evaluate_contact(bond, kin, radius_i, radius_j, friction, dt, deferred), false};
        const PairForce force = evaluate_bond(bond, kin, dt, deferred);
        if (!failure_criterion(bond.normal_force, bond.shear_force, bond_area(bond, thickness),
                               strength))
            return {force, false};
        // Broken at this evaluation: no force this step; the record keeps the spring
        // forces at failure for the crack catalogue.
        bond.intact = false;
        if (deferred != nullptr)
            *deferred = DashpotLink{};
        return {PairForce{}, true};
    }
};

struct ContactPairLaw {
    using Record = Contact;
    static constexpr bool skips_separated = true;
    double friction = 0.0;
    double dt = 0.0;

    // Apart: no force and no shear history (as evaluate_contact does for overlap <= 0).
    void separate(Contact& contact) const {
        contact.shear_force = 0.0;
        contact.normal_force = 0.0;
    }
    PairOutcome evaluate(Contact& contact, const PairKinematics& kin, double radius_i,
                         double radius_j, DashpotLink* deferred) const {
        return {evaluate_contact(contact, kin, radius_i, radius_j, friction, dt, deferred), false};
    }
};

} // namespace hfdem
