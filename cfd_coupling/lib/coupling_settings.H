#pragma once
// The settings of constant/couplingProperties (OpenFOAM dictionary), read once and checked:
//
//   coupling            on;          // off: the DEM runs without drag, the gas sees eps = 1
//   couplingInterval    50;          // DEM sub-steps per fluid step: dt_fluid = N dt_DEM
//   modelType           B;           // A (Zhou et al. 2010 set II) or B (set I)
//   voidFractionModel   divided;     // centre | divided
//   minVoidFraction     0.3;         // lower bound of the void fraction field (see below)
//   dragModel           DiFelice;    // SchillerNaumann | DiFelice | Gidaspow | KochHill | Beetstra
//   DiFeliceCoeffs { singleParticleCd Dallavalle; }     // or SchillerNaumann
//   GidaspowCoeffs { blending smooth; }                 // or switch
//   implicit            yes;         // drag partly in the matrix (-K/V U) + explicit remainder
//   interpolation       cellPoint;   // gas velocity at the particle: cell | cellPoint |
//                                    // cellPointFace (OpenFOAM's interpolation schemes)
//   rhoGas              1.2;         // gas density [kg/m3]; transportProperties holds nu
//   demCase             "case.toml"; // the DEM case file `burden run` reads (relative to the
//                                    // case folder): materials, contact, walls, pour, end time
//   demOverrides        ("feed.mass_flow_kg_per_s=30");  // optional: burden run --set
//   demParticles        "bed.toml";  // optional: particles placed by hand (DemBridge)
#include <string>
#include <vector>

#include "dictionary.H"
#include "cfd_coupling/lib/drag/drag_laws.hpp"

namespace burden::coupling {

enum class ModelType { A, B };
enum class VoidFractionModel { centre, divided };

/// Lower bound of the void fraction. Below random close packing (eps ~ 0.36) a cell value can
/// only come from the particle-volume sampling (a large particle in a small cell), so the
/// bound keeps the drag laws inside their fitted range; a case may lower it.
constexpr double kDefaultMinVoidFraction = 0.3;

/// Interpolation of the gas velocity to the particle's position in its cell (OpenFOAM's
/// interpolation<vector>::New names). cellPoint (tetrahedra of the cell centre and its face
/// triangles, linear in each) is second order; cell is the cell value (first order).
constexpr const char* kDefaultGasInterpolation = "cellPoint";

struct CouplingSettings {
  bool coupling_on = true;
  Foam::label interval = 1;
  ModelType model = ModelType::B;
  VoidFractionModel void_fraction_model = VoidFractionModel::centre;
  double min_void_fraction = kDefaultMinVoidFraction;
  drag::DragSelection drag;
  bool implicit = true;
  Foam::word interpolation = kDefaultGasInterpolation;
  double gas_density_kg_per_m3 = 0.0;
  Foam::fileName dem_case;
  std::vector<std::string> dem_overrides;
  Foam::fileName dem_particles;  // empty: none

  /// Reads and checks the dictionary; an unknown name is a FatalIOError listing valid names.
  static CouplingSettings read(const Foam::dictionary& dict);
};

}  // namespace burden::coupling
