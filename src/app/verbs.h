// The CLI verbs, one function each (src/app/verbs/<verb>.cpp), over plain option structs
// (main.cpp parses them). Each validates, calls the library, writes and prints.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "caricature/caricature.h"
#include "reconstruct/detect.h"
#include "transfer/transfer.h"

namespace facerig::app {

struct SampleArgs {
  std::filesystem::path out;
  unsigned seed = 1;
  bool quiet = false;
};
int run_sample(const SampleArgs& args);

struct FromIbugArgs {
  std::filesystem::path mesh, ibug, out;
  std::filesystem::path fill_from;  // a complete 68-point layout for points the file lacks
  bool quiet = false;
};
int run_landmarks_from_ibug68(const FromIbugArgs& args);

struct CheckLandmarksArgs {
  std::filesystem::path landmarks, mesh;  // mesh optional
};
int run_landmarks_check(const CheckLandmarksArgs& args);

struct DetectLandmarksArgs {
  std::filesystem::path scan, model, out, report;
  std::string units;    // of the scan when its file does not say
  int max_modes = -1;
  double open_jaw = reconstruct::DetectOptions{}.open_jaw;  // the open-jaw starts' weight
  bool use_texture = false;
  bool quiet = false;
};
int run_landmarks_detect(const DetectLandmarksArgs& args);

struct ConvertArgs {
  std::filesystem::path in, out;
  std::string gltf_mesh, morph_target, units;
  std::string axes;       // "-y,-x,-z": new x, y, z from old axes (a rotation)
  std::string translate;  // "X,Y,Z" added after the axes
  double scale = 1;       // multiplies every coordinate (after the axes, before the move)
  bool ascii = false;
};
int run_convert(const ConvertArgs& args);

struct InfoArgs {
  std::filesystem::path path;
  bool json = false;
};
int run_info(const InfoArgs& args);

struct CorrespondArgs {
  std::filesystem::path scan, landmarks, subject, out, report;
  std::string steps = "llLL";
  std::string format = "ply";  // --subject: format of each result
  bool trust_landmarks = false; // --subject: pin every landmark as given (the seed paper)
  std::string method = "track"; // --subject: track (the neutral followed onto each expression) or project
  bool quiet = false;
};
int run_correspond(const CorrespondArgs& args);

struct BuildArgs {
  std::filesystem::path subject, out, report;
  std::vector<std::filesystem::path> average;  // subject folders or rig GLBs to average
  bool detect_landmarks = false;  // captures without landmarks get detected ones (needs model)
  bool accept_unsure = false;     // go on when a detection's verdict is "not sure"
  std::filesystem::path model;
  bool trust_landmarks = false;
  std::string method = "track";  // track or project (correspond_subject)
  bool quiet = false;
};
int run_build(const BuildArgs& args);

struct PoseArgs {
  std::filesystem::path rig, out;
  std::string weights;
  bool quiet = false;
};
int run_pose(const PoseArgs& args);

struct AnimateArgs {
  std::filesystem::path rig, out;
  std::string keys;
  std::filesystem::path arkit_csv;  // a Live Link Face take instead of keys
  double timecode_fps = 60;         // the take's timecode frames per second
  double fps = 30;
  std::string curve = "linear";
  bool quiet = false;
};
int run_animate(const AnimateArgs& args);

struct AverageArgs {
  std::vector<std::filesystem::path> faces;
  std::filesystem::path out, report;
  bool scale = false;
  int texture_size = 1024;
  bool quiet = false;
};
int run_average(const AverageArgs& args);

struct CaricatureArgs {
  std::filesystem::path face, average, out;
  double factor = 1.5;
  bool pca = false;
  double smooth = caricature::CaricatureOptions{}.smooth;
  std::string align;  // "", "rigid" or "similarity"
  bool quiet = false;
};
int run_caricature(const CaricatureArgs& args);

struct TransferArgs {
  std::filesystem::path base, to, landmarks, out, report;
  bool detect_landmarks = false;  // --to is a raw scan whose landmarks are detected (needs model)
  bool accept_unsure = false;     // go on when the detection's verdict is "not sure"
  std::filesystem::path model;
  std::string method = "deformation";
  double smoothing = transfer::TransferOptions{}.smoothing, anchor = transfer::TransferOptions{}.anchor;
  std::string anchor_scale = transfer::anchor_scale_name(transfer::TransferOptions{}.anchor_scale);
  std::string units;  // of the --to mesh when its file does not say
  bool quiet = false;
};
int run_transfer(const TransferArgs& args);

struct ArkitArgs {
  std::filesystem::path face, out, report, landmarks, source, model;
  bool detect_landmarks = false, accept_unsure = false;
  // uniform: ICT's ARKit shapes are one offset on every identity, and on sim-dev's ICT people
  // (identity + ICT deltas) per-axis scaling raised ict-s002's mean error ratio 0.105 -> 0.163 (at mu 60).
  std::string method = "deformation";
  std::string anchor_scale = transfer::anchor_scale_name(transfer::TransferOptions::AnchorScale::uniform);
  // ICT's shapes are the model's own, not a capture's: no scan noise to low-pass, only the
  // resampling's. On sim-dev's ICT people mu 10 against transfer's 60: mean error ratio over the
  // 51 shapes 0.120 / 0.105 / 0.147 -> 0.109 / 0.096 / 0.139, ict-s003 48 -> 49 within 0.35.
  double smoothing = 10;
  std::string units;
  bool quiet = false;
};
int run_arkit(const ArkitArgs& args);

struct SpeakArgs {
  std::filesystem::path rig, out, visemes, text_file;
  std::filesystem::path audio;  // a recorded voice to time the visemes to (with its transcript)
  std::string text, lang = "en-us", expression;
  unsigned seed = 1;
  double fps = 30;
  bool video = false, quiet = false;
};
int run_speak(const SpeakArgs& args);
/// What run_speak writes (OUT.wav, OUT.visemes.json, OUT.glb, OUT.mp4 with --video) and the
/// speech's duration in seconds, without printing: for the studio.
struct Spoken {
  std::vector<std::filesystem::path> written;
  double duration = 0;
};
Spoken speak_to_files(const SpeakArgs& args);

struct ModelArgs {
  std::vector<std::filesystem::path> faces;
  std::filesystem::path ict, sfm, expressions, out;
  int max_modes = 50;
  bool scale = false, quiet = false;
};
int run_model_build(const ModelArgs& args);
int run_model_import(const ModelArgs& args);

struct ReconstructArgs {
  std::filesystem::path photo, landmarks, model, out, report;
  std::string camera = "orthographic";
  double focal = 0;        // pixels, for --camera perspective
  double sigma = 0.02;     // landmark noise relative to the eye-corner distance
  bool sigma_given = false;  // --sigma on the command line: fixed, not estimated
  double contour_sigma = 3;  // the jaw line's, relative to that
  double jaw_slide = 0.2;    // the jaw line's error along the outline, relative to across it
  bool feature_offsets = false;  // each feature (a brow, an eye, ...) may sit off the model's points
  int max_modes = -1;
  int texture_size = 1024;
  bool no_expressions = false, neutral = false;
  double expression_sigma = 0.3;
  double robust = 0;
  bool quiet = false;
};
int run_reconstruct(const ReconstructArgs& args);

struct RenderArgs {
  std::filesystem::path in, out, video, audio;
  std::string weights, view = "front", size, sheet, shapes, factors = "0.5,1,1.5";
  std::filesystem::path average, landmarks, compare;
  bool pca = false;
  double fps = 30;
  double vector_scale = 1;
  bool quiet = false;
};
int run_render(const RenderArgs& args);

struct DemoArgs {
  std::filesystem::path out = "demo-out";
  unsigned seed = 1;
  bool quiet = false;
};
int run_demo(const DemoArgs& args);

}  // namespace facerig::app
