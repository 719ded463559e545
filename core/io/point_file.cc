// OpenPointFile's format detection and the whole-file conveniences.
#include "core/io/point_file.h"

#include <algorithm>
#include <string_view>
#include <utility>

#include "core/io/file_reader.h"
#include "core/io/format_detect.h"
#include "core/io/io_errors.h"
#include "core/io/origin.h"
#include "core/io/output_file.h"
#include "core/io/readers.h"

namespace pcm {

namespace {

using io_internal::FileReader;

// By magic first ("ply" line, "OFF"/"NOFF"), else by extension.
Result<PointFormat> DetectFormat(FileReader& file) {
  std::string_view start(reinterpret_cast<const char*>(file.data()), file.available());
  if (io_internal::HasPlyMagic(start)) return PointFormat::kPly;
  if (io_internal::HasOffMagic(start)) return PointFormat::kOff;
  if (start.substr(0, 4) == "PCMZ") return PointFormat::kPcmz;
  std::string extension = io_internal::LowerExtension(file.path());
  if (extension == ".pcmz") return PointFormat::kPcmz;
  if (extension == ".ply") return PointFormat::kPly;
  if (extension == ".off") return PointFormat::kOff;
  if (extension == ".xyz" || extension == ".txt" || extension == ".pts" || extension == ".csv") {
    return PointFormat::kXyz;
  }
  return io_internal::FileError(file.path(),
                                "unknown format: no 'ply' or 'OFF' magic and extension " +
                                    io_internal::Quote(extension) +
                                    " is not one of .ply .off .xyz .txt .pts .csv .pcmz");
}

}  // namespace

Result<std::unique_ptr<PointSource>> OpenPointFile(const std::string& path,
                                                   const ReadOptions& options) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<FileReader> file, FileReader::Open(path));
  PCM_RETURN_IF_ERROR(file->Fill(16));
  if (file->available() == 0) return io_internal::FileError(path, "empty file");
  PointFormat format = options.format;
  if (format == PointFormat::kAuto) {
    PCM_ASSIGN_OR_RETURN(format, DetectFormat(*file));
  }
  switch (format) {
    case PointFormat::kPly:
      return io_internal::OpenPlySource(std::move(file), options);
    case PointFormat::kOff:
      return io_internal::OpenOffSource(std::move(file), options);
    case PointFormat::kPcmz: {
      PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzFileSource> source,
                           io_internal::OpenPcmzSource(std::move(file), options));
      return std::unique_ptr<PointSource>(std::move(source));
    }
    case PointFormat::kXyz:
    case PointFormat::kAuto:
      break;
  }
  return io_internal::OpenXyzSource(std::move(file), options);
}

Status CheckOutputFile(const std::string& path) {
  return io_internal::ResolveOutputPath(path).status();
}

Result<PointBatch> ReadRest(PointSource& source) {
  PointBatch all(source.info().attributes);
  if (source.info().point_count.has_value()) {
    // Capped: the declared count is not trusted with an allocation.
    all.Reserve(static_cast<size_t>(std::min<uint64_t>(*source.info().point_count, 1 << 24)));
  }
  for (;;) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source.Next());
    if (chunk.empty()) return all;
    all.AppendAll(chunk);
  }
}

Result<PointBatch> ReadPointFile(const std::string& path, const ReadOptions& options,
                                 Vec3d* origin) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSource> source, OpenPointFile(path, options));
  PCM_ASSIGN_OR_RETURN(PointBatch all, ReadRest(*source));
  const Vec3d& found = source->info().origin;
  if (origin != nullptr) {
    *origin = found;
  } else if (found != Vec3d::Zero()) {
    return FailedPreconditionError(path + ": coordinates beyond ±" +
                                   std::to_string(int(kPlainCoordinateLimit)) +
                                   " are read as offsets from an origin; this reader drops it");
  }
  return all;
}

Status WritePlyFile(const std::string& path, const PointBatch& points,
                    const std::vector<std::string>& comments, const Vec3d& origin) {
  PlyWriteOptions options{
      .attributes = points.attributes(), .comments = comments, .origin = origin};
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PointSink> sink, OpenPlyWriter(path, options));
  PCM_RETURN_IF_ERROR(sink->Write(points));
  return sink->Commit();
}

}  // namespace pcm
