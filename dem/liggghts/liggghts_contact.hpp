#pragma once
// The contact law of a case as LIGGGHTS `pair_style gran` / `fix wall/gran` arguments and the
// per-type `fix property/global` tables, derived exactly as burden's PairTable does.
//
//  linear  -> model hooke/stiffness: kn, kt = ratio kn; LIGGGHTS (absolute_damping off)
//             multiplies gamman, gammat by m* of the pair, so gamman = 2 ζ sqrt(kn / m*) and
//             gammat = ratio_t gamman sqrt(kt / kn) give burden's η_n = 2 ζ sqrt(m* K_n) and
//             η_t = ratio_t η_n sqrt(K_t / K_n) exactly for every size pair (ζ from e).
//  hertz   -> model hertz: youngsModulus, poissonsRatio per type, coefficientRestitution per
//             pair (burden's Tsuji dashpot is LIGGGHTS' own).
//  eq6     -> rolling_friction cdt with an equivalent coefficient (see rolling_coefficient).
#include <string>
#include <vector>

#include "dem/contact/contact_settings.hpp"
#include "dem/liggghts/liggghts_types.hpp"
#include "dem/particles/material.hpp"

namespace burden::dem::liggghts {

/// The relative speed of the reference impact that sets the rolling-friction equivalent.
constexpr double kRollingReferenceSpeed_m_per_s = 1.0;

struct ContactDeck {
  std::string model;                  // "model ... tangential ... [rolling_friction cdt]"
  std::vector<std::string> commands;  // fix property/global lines
  std::vector<std::string> notes;     // differences between the codes (deck header)
};

/// Needs every type already in `types` (walls included). impact_velocity_m_per_s: the
/// [simulation] value the linear-stiffness estimate uses when K_n is not given.
ContactDeck contact_deck(const TypeTable& types, const MaterialTable& materials,
                         const ContactSettings& contact, double impact_velocity_m_per_s);

}  // namespace burden::dem::liggghts
