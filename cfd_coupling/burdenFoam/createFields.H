// Fields of burdenFoam: kinematic pressure p [m2/s2], interstitial gas velocity U [m/s],
// void fraction (gas volume fraction) and the volumetric gas flux phi = (eps U)_f . S_f.
Info << "Reading field p\n" << endl;
volScalarField p(IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ,
                          IOobject::AUTO_WRITE),
                 mesh);

Info << "Reading field U\n" << endl;
volVectorField U(IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ,
                          IOobject::AUTO_WRITE),
                 mesh);

volScalarField voidfraction(IOobject("voidfraction", runTime.timeName(), mesh,
                                     IOobject::NO_READ, IOobject::AUTO_WRITE),
                            mesh, dimensionedScalar("one", dimless, 1.0),
                            zeroGradientFvPatchScalarField::typeName);

#include "createPhi.H"

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

singlePhaseTransportModel laminarTransport(U, phi);
autoPtr<incompressible::turbulenceModel> turbulence(
    incompressible::turbulenceModel::New(U, phi, laminarTransport));

#include "createFvOptions.H"

Info << "Reading couplingProperties\n" << endl;
IOdictionary couplingDict(IOobject("couplingProperties", runTime.constant(), mesh,
                                   IOobject::MUST_READ_IF_MODIFIED, IOobject::NO_WRITE));
const burden::coupling::CouplingSettings coupling =
    burden::coupling::CouplingSettings::read(couplingDict);
const burden::coupling::ModelType modelType = coupling.model;
const scalar nuGas = laminarTransport.nu()().average().value();

std::unique_ptr<burden::coupling::DemBridge> dem;
{
  // Relative to the case folder (the undecomposed one in a parallel run).
  const auto in_case = [&](const fileName& f) {
    return f.empty() || f.isAbsolute() ? f : runTime.globalPath() / f;
  };
  const fileName demPath = in_case(coupling.dem_case);
  std::vector<std::string> overrides = coupling.dem_overrides;
  if (args.found("demThreads"))
    overrides.push_back("simulation.threads=" + std::to_string(args.get<label>("demThreads")));
  try {
    dem = burden::coupling::DemBridge::from_case_file(demPath, overrides,
                                                      in_case(coupling.dem_particles));
  } catch (const std::exception& e) {
    FatalErrorInFunction << "DEM case " << demPath << ": " << e.what() << exit(FatalError);
  }
}
burden::coupling::CouplingCloud cloud(mesh, coupling, *dem);
