// Footage: one image sequence per camera, from a folder of PNG frames or from
// a video file, with the name mapping and frame offsets that synchronise
// cameras.
//
// In a footage folder DIR, camera C's frames are either
//   DIR/<file>/<frame>.png  (natural name order)  or  DIR/<file>.mp4 | .avi | .mkv | .mov
// where <file> is C itself, or the name `camera_map` gives it
// (--camera-map int_cam01_img=cam01: calibration name = file name). A camera
// with both a folder and a video is refused as ambiguous.
//
// Synchronisation: camera C's frame k is its file's frame k + offset(C)
// (--frame-offset cam01=3: cam01 starts 3 frames later into its file; the
// offset may be keyed by either name). After the offsets every camera must
// have the same number of frames — else an InputError naming the shorter file
// and its camera — unless `frames` asks for the first N, which every camera
// must then have.
//
// Frame names (of the silhouettes made from footage): when every camera is a
// PNG folder without an offset, frame k keeps its file's name; otherwise (a
// video or an offset anywhere) every camera's frame k is "%06d.png" % k, so
// the names agree across cameras.
#pragma once

#include <kcgmm/carve/image.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace kcgmm {

struct FootageOptions {
  std::map<std::string, std::string> camera_map;  // camera name → file name (without extension)
  std::map<std::string, long> frame_offsets;      // camera or file name → frames skipped at the start (≥ 0)
  long frames = 0;                                // 0: every frame; N: the first N (after the offsets)
};

// --camera-map's "a=b,c=d" is parsed by parse_camera_map (camera_files.hpp).
// "cam01=3,cam02=0" → offsets. Throws OptionError for a non-integer or negative value.
std::map<std::string, long> parse_frame_offsets(const std::string& text, const std::string& option = "--frame-offset");

struct CameraFootage {
  std::string camera;  // the camera's name (the calibration's)
  std::string path;    // the PNG folder or the video file
  bool video = false;
  long offset = 0;                     // frames skipped at the start of the file
  long frames = 0;                     // frames used (after the offset, at most options.frames)
  long file_frames = 0;                // frames in the file or folder
  int width = 0, height = 0;           // of the first frame
  double fps = 0;                      // video frame rate (0 for PNG folders)
  std::vector<std::string> png_files;  // PNG folder: every file name, sorted
  bool numbered = false;               // frame names are "%06d.png" (see above)
  // The name of frame k (see above).
  std::string frame_name(long k) const;
};

// The footage of `cameras` in `dir` (each must be found), or, when `cameras`
// is empty, of every sub-folder holding PNGs and every video file in `dir`
// (named by camera_map's inverse where it maps the file name). Opens every
// video (VideoReader: a file that does not decode is an InputError naming it
// and the camera), checks offsets and frame counts (see above). Throws
// InputError naming the folder or file; OptionError for an offset or map entry
// that names no camera.
std::vector<CameraFootage> find_footage(const std::string& dir, const std::vector<std::string>& cameras,
                                        const FootageOptions& options = {});

// The capture rate of the footage (Hz): the videos' common frame rate, for
// the pose records' "time" (track.hpp's TrackOptions::frame_rate) when no --fps
// is given. 0 when no camera is a video or no video states its rate. Throws
// InputError naming both files when two videos' rates differ by more than
// 0.1 % (the cameras would not be synchronised frame by frame).
double footage_frame_rate(const std::vector<CameraFootage>& footage);

// Reads one camera's frames 0, 1, … in order (RGB, or grey with channels 1).
class FootageReader {
 public:
  explicit FootageReader(const CameraFootage& footage, int channels = 3);
  ~FootageReader();
  FootageReader(FootageReader&&) noexcept;
  // Frame k ≥ the last one read (sequential; skipping forward decodes and
  // drops the frames between). Throws InputError naming the file, the camera
  // and the frame, also for k ≥ footage.frames.
  Image read(long k);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace kcgmm
