#pragma once
/// The DEM matrix source registered for a test with a fresh cache in the temporary folder `folder`.
#include <filesystem>
#include <memory>
#include <string>

#include "coupling/dem_source.hpp"
#include "plant/transfer.hpp"

namespace st::test {

inline std::shared_ptr<coupling::DemContext> fresh_dem_source(const std::string& folder) {
  auto ctx = std::make_shared<coupling::DemContext>();
  ctx->cache_dir = (std::filesystem::temp_directory_path() / folder / "cache").string();
  std::filesystem::remove_all(ctx->cache_dir);
  coupling::register_dem_source(plant::matrix_sources(), ctx);
  return ctx;
}

}  // namespace st::test
