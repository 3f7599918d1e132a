// The particles as an OpenFOAM lagrangian cloud, so that foamToVTK and paraFoam show
// particles and gas together (DESIGN.md, data flow 3). Each processor writes the particles
// in its own cells (its parcels of the last exchange: the DEM's positions at the exchange,
// the velocities with the implicit part taken).
#include "Cloud.H"
#include "IOField.H"
#include "passiveParticle.H"
#include "cfd_coupling/lib/coupling_cloud.H"

namespace burden::coupling {

using namespace Foam;

void write_particle_cloud(const fvMesh& mesh, const CouplingCloud& cloud) {
  Cloud<passiveParticle> particles(mesh, "burdenCloud", IDLList<passiveParticle>());
  DynamicList<vector> U, force;
  DynamicList<scalar> d;
  DynamicList<label> id;
  for (const CouplingCloud::Parcel& q : cloud.parcels()) {
    if (q.cell < 0) continue;
    particles.addParticle(new passiveParticle(mesh, q.position, q.cell));
    U.append(q.velocity);
    d.append(2.0 * q.radius);
    id.append(label(q.id));
    force.append(q.drag_force);
  }
  particles.write();
  IOField<vector> Uout(particles.fieldIOobject("U", IOobject::NO_READ), U);
  IOField<scalar> dout(particles.fieldIOobject("d", IOobject::NO_READ), d);
  IOField<vector> fout(particles.fieldIOobject("dragForce", IOobject::NO_READ), force);
  IOField<label> idout(particles.fieldIOobject("demId", IOobject::NO_READ), id);
  Uout.write();
  dout.write();
  fout.write();
  idout.write();
}

}  // namespace burden::coupling
