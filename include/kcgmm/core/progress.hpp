// Progress of a long run, the one callback type of the library: called with the
// units done and the units in all (frames, images, records) as each is done; the
// CLI turns it into a progress bar, the Python module into logging. Empty: no
// reports. Called on the calling thread, never concurrently.
#pragma once

#include <cstddef>
#include <functional>

namespace kcgmm {

using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

}  // namespace kcgmm
