// Reading a .vdb grid with libopenvdb (Debian libopenvdb-dev): the module
// libkcgmm_openvdb.so (vdb_module.hpp). What is read, and why in a sandbox: vdb.cpp.
#include "vdb/vdb_module.hpp"

#include <kcgmm/core/error.hpp>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <mutex>

namespace kcgmm::vdb_module {
namespace {

void initialize_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

bool readable_type(const std::string& type) {
  return type == openvdb::FloatGrid::gridType() || type == openvdb::DoubleGrid::gridType() ||
         type == openvdb::BoolGrid::gridType();
}

template <class GridT>
void append_active_voxels(const GridT& grid, const std::string& path, const FrameReadOptions& options,
                          PointSet& points) {
  const openvdb::Index64 count = grid.activeVoxelCount();
  if (count > options.limits.max_voxels)
    throw InputError(path, "grid '" + grid.getName() + "' has " + std::to_string(count) +
                               " active voxels, over the limit of " + std::to_string(options.limits.max_voxels));
  points.reserve(std::size_t(count));
  const openvdb::math::Transform& transform = grid.transform();
  auto add = [&](const openvdb::Coord& ijk) {
    const openvdb::Vec3d p = transform.indexToWorld(ijk);
    points.push_back(float(p.x()), float(p.y()), float(p.z()));
  };
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    if (it.isVoxelValue()) {
      add(it.getCoord());
    } else {
      openvdb::CoordBBox box;
      it.getBoundingBox(box);
      for (auto c = box.begin(); c; ++c) add(*c);
    }
  }
}

template <class GridT>
void append_grid(const openvdb::GridBase::Ptr& base, const std::string& path, const FrameReadOptions& options,
                 PointSet& points) {
  const auto grid = openvdb::gridPtrCast<GridT>(base);
  if constexpr (std::is_floating_point_v<typename GridT::ValueType>) {
    if (grid->getGridClass() == openvdb::GRID_LEVEL_SET) {
      const auto interior = openvdb::tools::sdfInteriorMask(*grid);
      interior->setTransform(grid->transform().copy());
      interior->setName(grid->getName());
      append_active_voxels(*interior, path, options, points);
      return;
    }
  }
  append_active_voxels(*grid, path, options, points);
}

PointSet read_with_openvdb(const std::string& path, const FrameReadOptions& options) {
  initialize_openvdb();
  PointSet points;
  points.source = path;
  try {
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    std::string chosen;
    std::string seen;
    for (auto name = file.beginName(); name != file.endName(); ++name) {
      const auto meta = file.readGridMetadata(name.gridName());
      seen += (seen.empty() ? "" : ", ") + name.gridName() + " (" + meta->valueType() + ")";
      if (!options.vdb_grid.empty() ? name.gridName() == options.vdb_grid : readable_type(meta->type())) {
        if (!readable_type(meta->type()))
          throw InputError(path, "grid '" + name.gridName() + "' holds " + meta->valueType() +
                                     " values; need float, double or bool");
        // The writer records the active voxel count: refuse before reading.
        if (const auto stored = meta->getMetadata<openvdb::Int64Metadata>("file_voxel_count");
            stored && std::uint64_t(stored->value()) > options.limits.max_voxels)
          throw InputError(path, "grid '" + name.gridName() + "' has " + std::to_string(stored->value()) +
                                     " active voxels, over the limit of " + std::to_string(options.limits.max_voxels));
        chosen = name.gridName();
        break;
      }
    }
    if (chosen.empty()) {
      if (!options.vdb_grid.empty())
        throw InputError(path,
                         "no grid named '" + options.vdb_grid + "' (grids: " + (seen.empty() ? "none" : seen) + ")");
      throw InputError(path, "no float, double or bool grid (grids: " + (seen.empty() ? "none" : seen) + ")");
    }
    const openvdb::GridBase::Ptr base = file.readGrid(chosen);
    file.close();
    const openvdb::Vec3d size = base->voxelSize();
    points.voxel_size = std::max({size.x(), size.y(), size.z()});
    if (base->isType<openvdb::FloatGrid>()) append_grid<openvdb::FloatGrid>(base, path, options, points);
    else if (base->isType<openvdb::DoubleGrid>()) append_grid<openvdb::DoubleGrid>(base, path, options, points);
    else append_grid<openvdb::BoolGrid>(base, path, options, points);
  } catch (const openvdb::Exception& e) {
    throw InputError(path, std::string("cannot read OpenVDB file: ") + e.what());
  } catch (const std::ios_base::failure& e) {
    throw InputError(path, std::string("cannot read OpenVDB file: ") + e.what());
  } catch (const std::bad_alloc&) {
    throw InputError(path, "cannot read OpenVDB file: out of memory (corrupt sizes?)");
  }
  return points;
}

// One thread: TBB's workers of a parent do not exist in a forked child.
PointSet read_on_one_thread(const std::string& path, const FrameReadOptions& options) {
  PointSet points;
  tbb::task_arena arena(1);
  arena.execute([&] { points = read_with_openvdb(path, options); });
  return points;
}

}  // namespace
}  // namespace kcgmm::vdb_module

extern "C" __attribute__((visibility("default"))) const kcgmm::vdb_module::Entry* kcgmm_openvdb_entry() {
  static const kcgmm::vdb_module::Entry entry{kcgmm::vdb_module::Entry::kVersion,
                                              kcgmm::vdb_module::read_on_one_thread};
  return &entry;
}
