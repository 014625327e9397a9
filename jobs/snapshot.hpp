#pragma once
// What the 3D view and the VTK export show of a sample: spheres (centre, radius, spin,
// coordination, mean stress) and the touching contacts with their forces, read from a stored
// engine checkpoint (a sample), a job's resumable state (a running job's checkpoint) or a stored
// snapshot of a test (encode_snapshot: the compact form a test stores along its loading). Plain
// data: the layers above serialise it (the REST API as JSON, analysis/vtk.hpp as .vtu files).
#include "engine/packing_io.hpp"
#include "engine/scene.hpp"

#include <cstddef>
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
    /// rad/s, each sphere's angular velocity: the engine integrates spins, not orientations, so
    /// a sphere's rotation since an earlier state is not known, its spin at this one is
    std::vector<Vec3> angvel;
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
/// The most bytes of snapshots one test stores: a large sample gets fewer than it asked for
/// (snapshots_within_budget), so that a 200 000-sphere test's 52 cannot fill a disk (12 GB).
inline constexpr std::size_t snapshot_budget_bytes = std::size_t(256) << 20;
/// Bytes of one stored snapshot per sphere, for the budget: 56 a sphere (centre, radius, spin)
/// and 56 a contact (ends, branch, force), at the 3 to 4 touching contacts a sphere of a dense
/// packing has (z = 6 to 8 over two spheres each).
inline constexpr std::size_t snapshot_bytes_per_sphere = 56 + 4 * 56;
/// How many of the `asked` snapshots over a test of `spheres` fit the budget with the start and
/// end ones (0 when even those fill it: the end one is stored anyway).
int snapshots_within_budget(int asked, std::size_t spheres);

/// The compact bytes a test stores of a snapshot (a few % of an engine checkpoint: no contact
/// history, no neighbour lists), and back. Coordination and mean stress are derived from the
/// contacts on decoding. decode_snapshot throws std::runtime_error for other bytes.
std::string encode_snapshot(const SampleSnapshot& s);
SampleSnapshot decode_snapshot(const std::string& bytes);

/// Each sphere's displacement from `first` to `now` (m): the change of its position in the
/// cell's own coordinates taken to the nearest image (a sphere that crossed the periodic
/// boundary did not move a cell length), mapped by the cell of `now`, less its position in
/// `first`. It includes the affine part of the cell's deformation. Empty when the two are not
/// of the same spheres.
std::vector<Vec3> displacement_since(const SampleSnapshot& first, const SampleSnapshot& now);

/// Its spheres and cell as a packing (engine/packing_io.hpp: the text other codes read and
/// sample.packing imports; no contact history).
Packing packing_of(const SampleSnapshot& s);

} // namespace vsl::jobs
