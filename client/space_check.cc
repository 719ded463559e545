#include "client/space_check.h"

#include <sys/stat.h>
#include <sys/statvfs.h>

#include <map>

#include "core/base/byte_size.h"

namespace pcm::client {

Status CheckFreeSpace(const std::vector<SpaceNeed>& needs) {
  struct Device {
    uint64_t free = 0;
    uint64_t needed = 0;
    std::string what;
  };
  std::map<dev_t, Device> devices;
  for (const SpaceNeed& need : needs) {
    if (need.bytes == 0) continue;
    struct stat where {};
    struct statvfs space {};
    if (::stat(need.dir.c_str(), &where) != 0 || ::statvfs(need.dir.c_str(), &space) != 0) {
      continue;
    }
    Device& device = devices[where.st_dev];
    device.free = uint64_t{space.f_bavail} * space.f_frsize;
    device.needed += need.bytes;
    device.what += (device.what.empty() ? "" : " and ") + need.what;
  }
  for (const auto& [id, device] : devices) {
    if (device.needed <= device.free) continue;
    return ResourceExhaustedError(device.what + ": at least " + FormatByteSize(device.needed) +
                                  " needed, " + FormatByteSize(device.free) +
                                  " free on its file system");
  }
  return Status::Ok();
}

}  // namespace pcm::client
