// facerig: the command-line front end. Parsing only; each verb lives in verbs/<verb>.cpp.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <malloc.h>
#include <spdlog/spdlog.h>

#include "app/studio.h"
#include "app/verbs.h"
#include "core/error.h"

using namespace facerig::app;

int main(int argc, char** argv) {
  // Freed blocks up to 256 MB stay with the process for the next allocation instead of going
  // back to the system, whose fresh pages each cost a fault (a model GLB, its parsed buffer
  // and its matrices are 50 MB). Measured (perf stat, 6 runs): facerig reconstruct with ICT's
  // 13 MB model 0.40 -> 0.32 s, 19.2k -> 14.5k page faults; landmarks detect 1.21 -> 1.19 s;
  // build 1.71 -> 1.65 s. (glibc's own threshold moves up only after a block is freed.)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"facerig " FACERIG_VERSION
               ": real 3D face scans into faces that move, speak and exaggerate"};
  app.require_subcommand(1);
  app.set_version_flag("--version", FACERIG_VERSION);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Print debug messages");

  SampleArgs sample;
  auto* s = app.add_subcommand("sample", "Write a synthetic sample subject (neutral + 6 expressions, range-scan-like meshes with textures and facerig-48 landmarks)");
  s->add_option("-o,--output", sample.out, "Subject folder to write")->required();
  s->add_option("--seed", sample.seed, "Seed of the identity, motion and noise")->capture_default_str();
  s->add_flag("--quiet", sample.quiet, "No progress output");

  auto* lm = app.add_subcommand("landmarks", "Landmark files: convert and check");
  lm->require_subcommand(1);
  FromIbugArgs from;
  auto* fi = lm->add_subcommand("from-ibug68", "Make facerig-48 landmarks from 68 iBUG points in 3D ('N x y z' lines) on a mesh");
  fi->add_option("mesh", from.mesh, "The mesh the points lie on")->required();
  fi->add_option("ibug68", from.ibug, "Text file of 'N x y z' lines, N the iBUG number")->required();
  fi->add_option("-o,--output", from.out, "facerig-48 landmark file to write")->required();
  fi->add_option("--fill-from", from.fill_from, "A complete 68-point 'N x y z' file of another face: points the input lacks are carried over by a similarity fit and snapped to the mesh");
  fi->add_flag("--quiet", from.quiet, "No progress output");
  CheckLandmarksArgs check;
  DetectLandmarksArgs det;
  auto* de = lm->add_subcommand("detect", "Find the 48 landmarks on a raw scan without clicks: a face model fitted to it (a coarse pose from the geometry, then pose, shape and expression fitted together). Exit status 3 when the fit doubts its result (\"not sure, check POINTS\"): the file is written all the same, to look at and mend");
  de->add_option("scan", det.scan, "The scan (.ply .obj .glb)")->required();
  de->add_option("--model", det.model, "A face model in template topology (facerig model import / model build)")->required();
  de->add_option("--units", det.units, "The scan's units when its file does not say (mm, cm, dm, m), or auto: unknown (overriding the file), the face's size is searched for");
  de->add_option("--max-modes", det.max_modes, "Fit only the first N modes (default: all)");
  de->add_option("--open-jaw", det.open_jaw, "Also start the two best candidates with the model's jaw-opening expression at this weight (0: never), so a mouth open wide is found open")
      ->capture_default_str()
      ->check(CLI::Range(0.0, facerig::reconstruct::kMaxExpressionWeight));
  de->add_flag("--use-texture", det.use_texture, "Refine the outer lip and eyelid points from the scan's registered texture (redness edges, dark lid lines)");
  de->add_option("--report", det.report, "Write per-point confidence, the pose and the fit as JSON");
  de->add_option("-o,--output", det.out, "Landmark file to write (facerig-48 JSON)")->required();
  de->add_flag("--quiet", det.quiet, "No progress output");
  auto* ck = lm->add_subcommand("check", "Validate a facerig-48 landmark file, and that it lies on a mesh");
  ck->add_option("landmarks", check.landmarks, "facerig-48 landmark file")->required();
  ck->add_option("mesh", check.mesh, "Mesh the landmarks must lie on (within 0.05 h)");

  ConvertArgs conv;
  auto* cv = app.add_subcommand("convert", "Convert a mesh between OBJ, PLY and GLB (vertex order kept)");
  cv->add_option("input", conv.in, "Mesh to read (.obj .ply .glb .gltf)")->required();
  cv->add_option("-o,--output", conv.out, "Mesh to write (.obj .ply .glb)")->required();
  cv->add_option("--gltf-mesh", conv.gltf_mesh, "glTF input: mesh or node name");
  cv->add_option("--morph-target", conv.morph_target, "glTF input: apply this morph target at weight 1");
  cv->add_option("--units", conv.units, "Relabel the input's units (mm cm dm m; the numbers unchanged), recorded in the output; default: the file's, else mm");
  cv->add_option("--axes", conv.axes,
                 "Re-orient: the new x,y,z as signed old axes, a rotation, e.g. --axes=-y,-x,-z "
                 "(write it with '=' when it starts with '-')");
  cv->add_option("--scale", conv.scale, "Multiply every coordinate (after --axes, before --translate), e.g. to give a scan in arbitrary units millimetres");
  cv->add_option("--translate", conv.translate, "Add X,Y,Z to every vertex (after --axes), e.g. --translate=0,0,-1200");
  cv->add_flag("--ascii", conv.ascii, "PLY output in ASCII");
  bool conv_quiet = false;
  cv->add_flag("--quiet", conv_quiet, "No progress output");

  InfoArgs info;
  auto* in = app.add_subcommand("info", "Describe a mesh, landmark file, .pts file or subject folder (validating it)");
  in->add_option("path", info.path, "File or subject folder")->required();
  in->add_flag("--json", info.json, "One line of JSON");

  CorrespondArgs corr;
  auto* co = app.add_subcommand("correspond", "Put a scan (or every scan of a subject) into template correspondence: 9648 vertices, 18944 triangles (template subdivided twice linearly, twice by Loop)");
  co->add_option("scan", corr.scan, "Scan mesh (.obj .ply .glb)");
  co->add_option("--landmarks", corr.landmarks, "facerig-48 landmark file of the scan");
  co->add_option("--subject", corr.subject, "Subject folder: correspond every capture");
  co->add_option("-o,--output", corr.out, "Result mesh (.obj .ply .glb), or the output folder with --subject")->required();
  co->add_option("--steps", corr.steps, "Subdivision steps, l linear, L Loop")->capture_default_str();
  co->add_option("--report", corr.report, "Write a JSON report (counts per step, misses, flips, residual, times)");
  co->add_option("--format", corr.format, "--subject: result format (ply, obj, glb)")->capture_default_str();
  co->add_flag("--trust-landmarks", corr.trust_landmarks, "--subject: every landmark as given (with --method project: pinned, the seed paper); by default contour points on a scan's edge fade out (track) or are predicted from the neutral (project)");
  co->add_option("--method", corr.method, "--subject: track (the person's corresponded neutral deformed onto each expression: the skin followed between the landmarks, holes bridged smoothly) or project (every scan on its own, the seed paper)")
      ->check(CLI::IsMember({"track", "project"}))
      ->capture_default_str();
  co->add_flag("--quiet", corr.quiet, "No progress output");

  BuildArgs build;
  auto* bu = app.add_subcommand("build", "Build a rig from a subject folder: correspondence, rigid alignment to the neutral, displacement shapes, as GLB with morph targets (--average: one rig from several people)");
  auto* bu_subject = bu->add_option("subject", build.subject, "Subject folder (subject.json)");
  auto* bu_average = bu->add_option("--average", build.average,
                                    "Average expression base: subject folders (or rigs, .glb) of several people, "
                                    "each normalised to a common size, averaged into one rig");
  bu_subject->excludes(bu_average);
  bu_average->excludes(bu_subject);
  bu->add_option("-o,--output", build.out, "Rig to write (.glb)")->required();
  bu->add_option("--report", build.report, "Write a JSON report (per capture: correspondence, motion removed, sizes)");
  bu->add_flag("--trust-landmarks", build.trust_landmarks, "Every landmark as given (with --method project: pinned, the seed paper)");
  bu->add_flag("--detect-landmarks", build.detect_landmarks, "Captures without a landmark file get landmarks found automatically (facerig landmarks detect; needs --model); they are written beside the rig, in OUT-landmarks/. A detection the fit doubts stops the build (exit 3) unless --accept-unsure");
  bu->add_flag("--accept-unsure", build.accept_unsure, "--detect-landmarks: go on with detected landmarks whose verdict is \"not sure\"");
  bu->add_option("--model", build.model, "--detect-landmarks: the face model to fit (facerig model import / model build)");
  bu->add_option("--method", build.method, "Correspondence of the expressions: track (from the neutral) or project (each scan on its own, the seed paper)")
      ->check(CLI::IsMember({"track", "project"}))
      ->capture_default_str();
  bu->add_flag("--quiet", build.quiet, "No progress output");

  PoseArgs pose;
  auto* po = app.add_subcommand("pose", "A face from a rig and shape weights: P0 + sum w_k M^k");
  po->add_option("rig", pose.rig, "Rig (.glb)")->required();
  po->add_option("--weights", pose.weights, "joy=0.6,surprise=0.3")->required();
  po->add_option("-o,--output", pose.out, "Face to write (.obj .ply .glb)")->required();
  po->add_flag("--quiet", pose.quiet, "No progress output");

  AnimateArgs anim;
  auto* an = app.add_subcommand("animate", "A glTF animation of a rig's shape weights from keys");
  an->add_option("rig", anim.rig, "Rig (.glb)")->required();
  auto* an_keys = an->add_option("--keys", anim.keys, "\"0:neutral; 1:joy=1; 2:joy=1,surprise=0.3; 3:neutral\" (TIME in seconds)");
  an->add_option("--arkit-csv", anim.arkit_csv, "A Live Link Face take (CSV: Timecode,BlendShapeCount,EyeBlinkLeft,...; docs/arkit.md) driving a rig with ARKit's names (facerig arkit)")->excludes(an_keys);
  an->add_option("--timecode-fps", anim.timecode_fps, "--arkit-csv: frames per second of the take's timecode (HH:MM:SS:FF)")->capture_default_str()->check(CLI::PositiveNumber);
  an->add_option("--fps", anim.fps, "Frames per second of the sampled weights")->capture_default_str();
  an->add_option("--curve", anim.curve, "linear (as in the paper) or smooth (eased)")->capture_default_str();
  an->add_option("-o,--output", anim.out, "Animated GLB to write")->required();
  an->add_flag("--quiet", anim.quiet, "No progress output");

  AverageArgs avg;
  auto* av = app.add_subcommand("average", "The average face of faces in template topology: generalised Procrustes, mean of each vertex, mean texture, principal components");
  av->add_option("faces", avg.faces, "Rigs (.glb) or corresponded meshes (.obj .ply .glb), two or more")->required();
  av->add_option("-o,--output", avg.out, "Average face to write (.glb)")->required();
  av->add_flag("--scale", avg.scale, "Align with a uniform scale too (average the shapes, not the sizes)");
  av->add_option("--texture-size", avg.texture_size, "Side of the mean texture in pixels")->capture_default_str();
  av->add_option("--report", avg.report, "Write a JSON report (per face: alignment, distance to the mean; components)");
  av->add_flag("--quiet", avg.quiet, "No progress output");

  CaricatureArgs car;
  auto* ca = app.add_subcommand("caricature", "Push a face away from the average (F > 1) or pull it closer (F < 1): P' = A + F (P - A); a rig stays a rig");
  ca->add_option("face", car.face, "Rig (.glb) or corresponded mesh")->required();
  ca->add_option("--average", car.average, "Average face from facerig average (.glb)")->required();
  ca->add_option("--factor", car.factor, "F: above 1 caricature, 0 to 1 anti-caricature")->capture_default_str();
  ca->add_flag("--pca", car.pca, "Exaggerate in the average's principal components, each by how unusual it is (its variance), not how large");
  ca->add_option("--smooth", car.smooth, "Exaggerate only the smooth part of P - A (this strength; 0: all of it, detail and noise too)")->capture_default_str();
  ca->add_option("--align", car.align, "rigid or similarity (default: as the average was made)");
  ca->add_option("-o,--output", car.out, "Face or rig to write (.glb .obj .ply)")->required();
  ca->add_flag("--quiet", car.quiet, "No progress output");

  TransferArgs tra;
  ArkitArgs ark;
  auto* ak = app.add_subcommand("arkit", "ARKit's 52 blendshapes (eyeBlinkLeft ... tongueOut, Apple's order) on any face, transferred from a source that has them (ICT-FaceKit's)");
  ak->add_option("face", ark.face, "A raw scan (with --landmarks or --detect-landmarks), a face in template topology (correspond, reconstruct), or a rig (it keeps its own shapes)")->required();
  ak->add_option("--source", ark.source, "Face in template topology with ARKit's shapes: `facerig model import --ict DIR --expressions DIR/expressions -o ict.glb` (default: --model)");
  auto* ak_lm = ak->add_option("--landmarks", ark.landmarks, "facerig-48 landmarks of a raw scan");
  ak->add_flag("--detect-landmarks", ark.detect_landmarks, "The face is a raw scan without landmarks: find them (needs --model); a detection the fit doubts stops here (exit 3) unless --accept-unsure")->excludes(ak_lm);
  ak->add_flag("--accept-unsure", ark.accept_unsure, "--detect-landmarks: go on with points whose verdict is \"not sure\"");
  ak->add_option("--model", ark.model, "--detect-landmarks: the face model to fit; also the --source when it has ARKit's shapes");
  ak->add_option("--method", ark.method, "Transfer method: deformation, bbox, copy (facerig transfer)")->capture_default_str();
  ak->add_option("--smoothing", ark.smoothing, "Low-pass strength for the source's shapes (facerig transfer --smoothing; less here: a model's shapes carry no scan noise)")->capture_default_str()->check(CLI::NonNegativeNumber);
  ak->add_option("--anchor-scale", ark.anchor_scale, "deformation: the anchor's size per axis (bbox) or uniform (facerig transfer)")->capture_default_str()->check(CLI::IsMember({"bbox", "uniform"}));
  ak->add_option("--units", ark.units, "Units of the face's mesh (mm cm dm m) when its file does not say; default: mm");
  ak->add_option("-o,--output", ark.out, "Rig to write (.glb): the 52 shapes in ARKit's order, then the face's own others, eyes_closed")->required();
  ak->add_option("--report", ark.report, "Write a JSON report (each ARKit shape's source, what is missing, the transfer, times)");
  ak->add_flag("--quiet", ark.quiet, "No progress output");

  auto* tr = app.add_subcommand("transfer", "Give another face a base rig's shapes from its neutral alone: deformation transfer or the paper's bounding-box scaling");
  tr->add_option("base", tra.base, "Base rig (.glb)")->required();
  tr->add_option("--to", tra.to, "The target: a neutral scan (with --landmarks), a mesh in template topology, or a rig (it keeps its shapes)")->required();
  auto* tr_lm = tr->add_option("--landmarks", tra.landmarks, "facerig-48 landmarks of a raw neutral scan given to --to");
  tr->add_flag("--detect-landmarks", tra.detect_landmarks, "--to is a raw scan without landmarks: find them automatically (needs --model); a detection the fit doubts stops here (exit 3) unless --accept-unsure")->excludes(tr_lm);
  tr->add_flag("--accept-unsure", tra.accept_unsure, "--detect-landmarks: go on with detected landmarks whose verdict is \"not sure\"");
  tr->add_option("--model", tra.model, "--detect-landmarks: the face model to fit (facerig model import / model build)");
  tr->add_option("--method", tra.method, "deformation (Sumner & Popovic, anchored), bbox (the paper's eqs. 4-6), copy (the displacements as they are) or none (zero shapes, a baseline)")->capture_default_str();
  tr->add_option("--smoothing", tra.smoothing, "Low-pass strength for the base's shapes before transfer (0: as they are): the base's scan noise is not its expression")->capture_default_str()->check(CLI::NonNegativeNumber);
  tr->add_option("--anchor", tra.anchor, "deformation: each vertex's pull towards the base's displacement at the target's size (0: gradients alone)")->capture_default_str()->check(CLI::NonNegativeNumber);
  tr->add_option("--anchor-scale", tra.anchor_scale, "deformation: the target's size in the anchor, per axis from the bounding boxes (bbox, the paper's scaling) or one ratio of the centroid sizes (uniform)")->capture_default_str()->check(CLI::IsMember({"bbox", "uniform"}));
  tr->add_option("--units", tra.units, "Units of the --to mesh (mm cm dm m) when its file does not say; default: mm");
  tr->add_option("-o,--output", tra.out, "Rig to write (.glb)")->required();
  tr->add_option("--report", tra.report, "Write a JSON report (alignment, scales, each shape's roughness, times)");
  tr->add_flag("--quiet", tra.quiet, "No progress output");

  SpeakArgs spk;
  auto* sp = app.add_subcommand("speak", "Speak typed text (espeak-ng audio and phonemes) or a recorded voice with its transcript (--audio): visemes with coarticulation, blinks and an expression; writes OUT.wav, OUT.visemes.json, OUT.glb (and OUT.mp4)");
  sp->add_option("rig", spk.rig, "Rig (.glb) with viseme_* shapes, or any rig with --visemes")->required();
  sp->add_option("text", spk.text, "The text, UTF-8");
  sp->add_option("--text", spk.text, "The text (the same as the positional); with --audio, the recording's transcript");
  sp->add_option("--text-file", spk.text_file, "Read the text from this UTF-8 file instead");
  sp->add_option("--audio", spk.audio, "A recorded voice (WAV, FLAC, Ogg; any rate, any channels) to time the visemes to; --text is its transcript; OUT.wav is this recording");
  sp->add_option("--lang", spk.lang, "espeak-ng voice: en-us, pt-br, pt")->capture_default_str();
  sp->add_option("--visemes", spk.visemes, "A viseme rig (viseme_* and eyes_closed shapes, template topology): its shapes are transferred onto the rig first");
  sp->add_option("--expression", spk.expression, "Shapes held while speaking, e.g. joy=0.4");
  sp->add_option("--seed", spk.seed, "Seed of the blink times")->capture_default_str();
  sp->add_option("--fps", spk.fps, "Frames per second of the weight tracks")->capture_default_str();
  sp->add_flag("--video", spk.video, "Also render OUT.mp4 with the sound");
  sp->add_option("-o,--output", spk.out, "Output path without extension: OUT.wav, OUT.visemes.json, OUT.glb")->required();
  sp->add_flag("--quiet", spk.quiet, "No progress output");

  ModelArgs mdl;
  auto* mo = app.add_subcommand("model", "Face models in template topology (mean + modes of one standard deviation, as GLB): build or import");
  mo->require_subcommand(1);
  auto* mb = mo->add_subcommand("build", "A model from faces in template topology: generalised Procrustes, mean, principal components; rigs' shapes, averaged, become its expressions");
  mb->add_option("faces", mdl.faces, "Rigs (.glb) or corresponded meshes, two or more")->required();
  mb->add_option("--max-modes", mdl.max_modes, "Principal components kept (at most #faces - 1)")->capture_default_str();
  mb->add_flag("--scale", mdl.scale, "Align with a uniform scale too");
  mb->add_option("-o,--output", mdl.out, "Model to write (.glb)")->required();
  mb->add_flag("--quiet", mdl.quiet, "No progress output");
  ModelArgs imp;
  auto* mi = mo->add_subcommand("import", "Import a face model into the template: ICT-FaceKit's identity modes or the Surrey Face Model");
  auto* mi_ict = mi->add_option("--ict", imp.ict, "ICT-FaceKit folder (generic_neutral_mesh.obj, facerig48.json, identities/)");
  auto* mi_sfm = mi->add_option("--sfm", imp.sfm, "Surrey Face Model shape file (sfm_shape_3448.bin; facerig48.json beside it)");
  mi->add_option("--expressions", imp.expressions, "Expressions too: --sfm its blendshapes (expression_blendshapes_3448.bin), --ict its folder of expression OBJs (DIR/expressions)");
  mi_ict->excludes(mi_sfm);
  mi_sfm->excludes(mi_ict);
  mi->add_option("--max-modes", imp.max_modes, "Modes kept")->capture_default_str();
  mi->add_option("-o,--output", imp.out, "Model to write (.glb)")->required();
  mi->add_flag("--quiet", imp.quiet, "No progress output");

  ReconstructArgs rec;
  auto* rc = app.add_subcommand("reconstruct", "A 3D face from one photo and its 2D iBUG landmarks (68 or 51 points) through a face model; textured from the photo");
  rc->add_option("photo", rec.photo, "The photo (.png .jpg)")->required();
  rc->add_option("--landmarks", rec.landmarks, "Its landmarks, a 300-W .pts file (iBUG-68, or the 51 points without the jaw line)")->required();
  rc->add_option("--model", rec.model, "A face model in template topology (facerig model build / model import)")->required();
  rc->add_option("--camera", rec.camera, "orthographic (scaled, the default) or perspective (needs --focal)")->capture_default_str();
  rc->add_option("--focal", rec.focal, "--camera perspective: the focal length in pixels");
  auto* rc_sigma = rc->add_option("--sigma", rec.sigma, "Landmark noise as a share of the eye-corner distance, fixed (default: estimated from the fit's residuals, from 0.02): larger trusts the model's mean more");
  rc->add_flag("--no-expressions", rec.no_expressions, "Fit identity only (default: the model's expressions too, when it has them)");
  rc->add_flag("--neutral", rec.neutral, "Write the face without the expressions fitted: the person's neutral, for transfer");
  rc->add_option("--expression-sigma", rec.expression_sigma, "Prior on each expression weight (weights kept in 0..1)")->capture_default_str();
  rc->add_option("--robust", rec.robust, "Landmarks far off the fit lose weight (Cauchy, at this many times the measured noise; 0: off)")->capture_default_str();
  rc->add_option("--contour-sigma", rec.contour_sigma, "The jaw line's noise relative to the inner points'")->capture_default_str();
  rc->add_option("--jaw-slide", rec.jaw_slide, "How much a jaw-line point's error along the outline counts against its error across it (0: it slides freely, 1: a fixed point)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  rc->add_flag("--feature-offsets", rec.feature_offsets, "Landmarks of another convention than the model's: each feature (a brow, an eye, the nose's bridge or base, the outer or inner lips) may sit off the model's points by one shift, its spread measured from the fit (reported; the face's own points are what reprojection_px scores)");
  rc->add_option("--max-modes", rec.max_modes, "Fit only the first N modes (default: all)");
  rc->add_option("--texture-size", rec.texture_size, "Texture width and height in pixels")->capture_default_str();
  rc->add_option("--report", rec.report, "Write the fit (camera, pose, coefficients, reprojection error per landmark) as JSON");
  rc->add_option("-o,--output", rec.out, "The face to write (.glb, or .obj/.ply)")->required();
  rc->add_flag("--quiet", rec.quiet, "No progress output");

  StudioArgs stu;
  auto* su = app.add_subcommand("studio", "A local web page to play with faces: sliders, animation, typed speech, caricature, transfer, a landmark tool");
  su->add_option("rigs", stu.rigs, "Rigs (.glb) to open; copied into the workspace");
  su->add_option("--port", stu.port, "TCP port (0: any free one)")->capture_default_str();
  su->add_option("--host", stu.host, "Address to listen on (only this machine by default)")->capture_default_str();
  su->add_option("--workspace", stu.workspace, "The folder every file of the studio lives in")->capture_default_str();
  su->add_option("--average", stu.average, "An average face (facerig average) for the caricature slider");
  su->add_option("--max-upload-mb", stu.max_upload_mb, "Largest upload accepted")->capture_default_str();
  su->add_option("--web", stu.web, "The page's folder (default: web/studio of the checkout)");
  su->add_option("--three", stu.three, "three.js's npm folder (default: tools/js/node_modules/three)");
  su->add_flag("--quiet", stu.quiet, "No progress output");

  RenderArgs rend;
  auto* re = app.add_subcommand("render", "Render a mesh, rig or animation offscreen: a picture, a figure sheet or a video with sound");
  re->add_option("input", rend.in, "Mesh (.obj .ply .glb) or rig / animation (.glb)")->required();
  re->add_option("-o,--output", rend.out, "Image to write (.png .jpg)");
  re->add_option("--weights", rend.weights, "Pose the rig first: joy=0.6,surprise=0.3");
  re->add_option("--view", rend.view, "front, left, right or three-quarter")->capture_default_str();
  re->add_option("--size", rend.size, "WIDTHxHEIGHT of the picture or video (default 640x480), of one cell of a sheet (default 220x260)");
  re->add_option("--sheet", rend.sheet, "A figure sheet: expressions (0-100 %), heatmap (|M| colour map), vectors, shapes (each at full weight), or caricature (with --average)");
  re->add_option("--average", rend.average, "--sheet caricature: the average face (facerig average)");
  re->add_option("--factors", rend.factors, "--sheet caricature: the columns, e.g. 0.5,1,1.5")->capture_default_str();
  re->add_flag("--pca", rend.pca, "--sheet caricature: a second row exaggerated in the principal components");
  re->add_option("--shapes", rend.shapes, "--sheet: these shapes only, in this order (joy,fear)");
  re->add_option("--vector-scale", rend.vector_scale, "--sheet vectors: draw displacements this many times longer")->capture_default_str();
  re->add_option("--video", rend.video, "Render the GLB's animation to this MP4 (H.264), frame by frame");
  re->add_option("--audio", rend.audio, "--video: a WAV to mux in (AAC); the video lasts at least as long");
  re->add_option("--fps", rend.fps, "--video: frames per second")->capture_default_str();
  re->add_option("--landmarks", rend.landmarks, "A picture: draw these facerig-48 points (red) and turn the mesh so that --view is as the points face");
  re->add_option("--compare", rend.compare, "With --landmarks: a second set drawn in blue (the given points beside detected ones), joined to the first by lines");
  re->add_flag("--quiet", rend.quiet, "No progress output");

  DemoArgs demo;
  auto* dm = app.add_subcommand("demo", "Run the whole pipeline on built-in sample data");
  dm->add_option("-o,--output", demo.out, "Output folder")->capture_default_str();
  dm->add_option("--seed", demo.seed, "Seed of the sample subject")->capture_default_str();
  dm->add_flag("--quiet", demo.quiet, "No progress output");

  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::warn);
  spdlog::set_pattern("%l: %v");
  try {
    if (*s) return run_sample(sample);
    if (*fi) return run_landmarks_from_ibug68(from);
    if (*ck) return run_landmarks_check(check);
    if (*de) return run_landmarks_detect(det);
    if (*cv) return run_convert(conv);
    if (*in) return run_info(info);
    if (*co) return run_correspond(corr);
    if (*bu) return run_build(build);
    if (*po) return run_pose(pose);
    if (*an) return run_animate(anim);
    if (*re) return run_render(rend);
    if (*av) return run_average(avg);
    if (*tr) return run_transfer(tra);
    if (*ak) return run_arkit(ark);
    if (*sp) return run_speak(spk);
    if (*mb) return run_model_build(mdl);
    if (*mi) return run_model_import(imp);
    if (*ca) return run_caricature(car);
    if (*rc) {
      rec.sigma_given = rc_sigma->count() > 0;
      return run_reconstruct(rec);
    }
    if (*su) return run_studio(stu);
    if (*dm) return run_demo(demo);
  } catch (const facerig::UnsureError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  } catch (const facerig::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
