#pragma once
// What the 3D view and the VTK export show of a sample: spheres (centre, radius, coordination,
// mean stress) and the touching contacts with their forces, read from a stored engine
// checkpoint (a sample) or a job's resumable state (a running job's checkpoint). Plain data:
// the layers above serialise it (the REST API as JSON, analysis/vtk.hpp as .vtu files).
#include "engine/packing_io.hpp"
#include "engine/scene.hpp"

#include <string>
#include <vector>

namespace vsl::jobs {

struct SnapshotContact {
    Index i = 0, j = 0;
    Vec3 branch = Vec3::Zero(); ///< m, from the centre of i to the centre of j's image
    Vec3 force = Vec3::Zero();  ///< N, the contact force on j (i gets the opposite)
    double normal_force = 0;    ///< N, compression-positive (adhesion pulls: negative)
};

struct SampleSnapshot {
    Mat3 h = Mat3::Identity(); ///< m, the cell's edge vectors as columns
    double time = 0;           ///< s, the scene's time
    std::vector<Vec3> position;
    std::vector<double> radius;
    std::vector<int> coordination;      ///< touching contacts of each sphere
    std::vector<double> mean_stress_Pa; ///< tr(sigma_k) / 3 of each sphere (Love-Weber on it)
    std::vector<SnapshotContact> contacts;
};

/// The snapshot of a scene as it stands (positions wrapped into the cell at its last rebuild).
SampleSnapshot snapshot_of(const Scene& s);
/// From an engine checkpoint (a stored sample's bytes). Throws std::runtime_error if the bytes
/// are not a checkpoint.
SampleSnapshot snapshot_from_checkpoint(const std::string& bytes);
/// From a job's resumable state (save_job_state); std::runtime_error when it holds no scene yet
/// (a job still making its cloud).
SampleSnapshot snapshot_from_job_state(const std::string& bytes);
/// Its spheres and cell as a packing (engine/packing_io.hpp: the text other codes read and
/// sample.packing imports; no contact history).
Packing packing_of(const SampleSnapshot& s);

} // namespace vsl::jobs
