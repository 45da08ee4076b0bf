// Speech: phoneme events in order and inside the audio, cues spanning it without gaps, lips
// closing at every p and m, both languages, built-in visemes, clear errors.
#include <gtest/gtest.h>

#include "core/files.h"
#include "io/gltf.h"
#include "landmarks/facerig48.h"
#include "rig/rig.h"
#include "speech/builtin_visemes.h"
#include "speech/tts.h"
#include "speech/visemes.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

TEST(Speech, EventsAreOrderedInsideTheAudioAndCuesSpanIt) {
  for (const auto& [text, lang] : {std::pair{"Hello world, this is a talking face.", "en-us"},
                                   std::pair{"Olá, eu sou um rosto que fala.", "pt-br"}}) {
    SCOPED_TRACE(lang);
    const speech::Speech s = speech::synthesise(text, lang);
    EXPECT_GT(s.duration(), 1.0);
    ASSERT_GT(s.phonemes.size(), 15u);
    for (std::size_t i = 0; i < s.phonemes.size(); ++i) {
      EXPECT_GE(s.phonemes[i].time, 0);
      EXPECT_LE(s.phonemes[i].time, s.duration());
      if (i) {
        EXPECT_GE(s.phonemes[i].time, s.phonemes[i - 1].time);
      }
    }
    const auto cues = speech::cues_of(s);
    ASSERT_FALSE(cues.empty());
    EXPECT_DOUBLE_EQ(cues.front().start, 0);
    EXPECT_DOUBLE_EQ(cues.back().end, s.duration());
    int voiced = 0;
    for (std::size_t i = 0; i < cues.size(); ++i) {
      EXPECT_LT(cues[i].start, cues[i].end);
      if (i) {
        EXPECT_DOUBLE_EQ(cues[i].start, cues[i - 1].end);  // no gaps
      }
      voiced += cues[i].viseme != "sil";
    }
    EXPECT_GT(voiced, 12);
    const auto tracks = speech::motion_tracks(s, cues);
    // The tracks span the audio to a frame.
    EXPECT_NEAR(double(tracks.frames - 1) / tracks.fps, s.duration(), 1.0 / tracks.fps);
    for (const auto& [name, w] : tracks.weights) {
      EXPECT_EQ(int(w.size()), tracks.frames) << name;
      for (double v : w) {
        EXPECT_GE(v, 0) << name;
        EXPECT_LE(v, 1 + 1e-12) << name;
      }
    }
  }
}

TEST(Speech, LipsCloseAtEveryBilabial) {
  for (const auto& [text, lang, closures] : {std::tuple{"papa", "pt-br", 2}, std::tuple{"mamãe", "pt-br", 2},
                                             std::tuple{"Bob mops up", "en-us", 5}}) {
    SCOPED_TRACE(text);
    const speech::Speech s = speech::synthesise(text, lang);
    const auto cues = speech::cues_of(s);
    const auto tracks = speech::motion_tracks(s, cues);
    const auto& pp = tracks.weights.at("viseme_PP");
    int seen = 0;
    for (const auto& c : cues) {
      if (c.viseme != "PP") continue;
      ++seen;
      const int f = int(std::lround(0.5 * (c.start + c.end) * tracks.fps));
      EXPECT_DOUBLE_EQ(pp[std::size_t(std::min(f, tracks.frames - 1))], 1.0) << c.phoneme << " at " << c.start;
    }
    EXPECT_EQ(seen, closures);
  }
}

TEST(Speech, VisemeTablesAndErrors) {
  EXPECT_EQ(speech::viseme_names().size(), 15u);
  EXPECT_EQ(speech::viseme_of("p", "en-us"), "PP");
  EXPECT_EQ(speech::viseme_of("oU", "en-us"), "O");
  EXPECT_EQ(speech::viseme_of("u~", "pt-br"), "U");
  EXPECT_EQ(speech::viseme_of("_:", "pt"), "sil");  // pt reads the pt-br table
  EXPECT_NE(error_of([] { speech::synthesise("   ", "en-us"); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([] { speech::synthesise("hello", "xx-yy"); }).find("xx-yy"), std::string::npos);
  EXPECT_NE(error_of([] { speech::viseme_of("a", "klingon"); }).find("klingon"), std::string::npos);
}

TEST(Speech, BlinksAreSeededAndTheExpressionIsHeld) {
  const speech::Speech s = speech::synthesise("This sentence is long enough for the eyes to blink a few times, "
                                              "and for the smile to stay on the face all along.", "en-us");
  speech::MotionOptions o;
  o.expression["joy"] = 0.4;
  const auto a = speech::motion_tracks(s, speech::cues_of(s), o);
  const auto b = speech::motion_tracks(s, speech::cues_of(s), o);
  EXPECT_EQ(a.weights.at("eyes_closed"), b.weights.at("eyes_closed"));
  o.seed = 7;
  EXPECT_NE(speech::motion_tracks(s, speech::cues_of(s), o).weights.at("eyes_closed"), a.weights.at("eyes_closed"));
  const auto& eyes = a.weights.at("eyes_closed");
  EXPECT_DOUBLE_EQ(*std::max_element(eyes.begin(), eyes.end()), 1.0);
  const auto& joy = a.weights.at("joy");
  EXPECT_NEAR(joy[std::size_t(a.frames / 2)], 0.4, 0.25);  // held mid-sentence (eased at closures)
  EXPECT_DOUBLE_EQ(joy.front(), 0.0);                     // ramped in
}

TEST(Speech, BuiltInVisemesMoveTheMouthAndCloseTheEyes) {
  const rig::Rig& r = test::sample_rig();
  const auto shapes = speech::builtin_visemes(r.neutral);
  ASSERT_EQ(shapes.size(), 15u);
  auto find = [&](const std::string& n) -> const MorphTarget& {
    for (const auto& s : shapes)
      if (s.name == n) return s;
    throw std::runtime_error(n);
  };
  auto at = [&](const MorphTarget& s, const char* l) {
    return Eigen::Vector3d(r.neutral.V.row(landmarks::index_of(l)) + s.D.row(landmarks::index_of(l)));
  };
  // aa opens the mouth (inner lips more than 8 mm apart, up the face), PP closes it.
  const Eigen::Vector3d up = (r.neutral.V.row(landmarks::index_of("nose_bridge")) - r.neutral.V.row(landmarks::index_of("chin"))).normalized();
  const auto gap = [&](const MorphTarget& s) { return (at(s, "lip_upper_inner_c") - at(s, "lip_lower_inner_c")).dot(up); };
  EXPECT_GT(gap(find("viseme_aa")), 8.0);
  EXPECT_LT(std::abs(gap(find("viseme_PP"))), 0.3);
  // U narrows the mouth; I widens it.
  const auto width = [&](const MorphTarget& s) { return (at(s, "mouth_corner_l") - at(s, "mouth_corner_r")).norm(); };
  const double rest = (r.neutral.V.row(landmarks::index_of("mouth_corner_l")) - r.neutral.V.row(landmarks::index_of("mouth_corner_r"))).norm();
  EXPECT_LT(width(find("viseme_U")), 0.8 * rest);
  EXPECT_GT(width(find("viseme_I")), 1.05 * rest);
  // eyes_closed brings each upper lid to its lower one.
  for (const char* s : {"r", "l"}) {
    const std::string side(s);
    const auto& e = find("eyes_closed");
    EXPECT_LT((at(e, ("eye_upper_" + side).c_str()) - at(e, ("eye_lower_" + side).c_str())).norm(), 1.5) << side;
  }
}

TEST(SpeechCli, SpeakWritesSoundTimelineAndAnimation) {
  const fs::path dir = test::scratch("speech_cli");
  rig::write_rig(dir / "rig.glb", test::sample_rig());
  auto r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' 'Olá, eu sou um rosto que fala.' --lang pt-br --expression joy=0.4 -o '" +
                         (dir / "ola").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read_file(dir / "ola.visemes.json"));
  EXPECT_EQ(j["language"], "pt-br");
  EXPECT_EQ(j["audio"], "ola.wav");
  EXPECT_DOUBLE_EQ(j["cues"].back()["end"].get<double>(), j["duration"].get<double>());
  EXPECT_TRUE(j["tracks"].contains("viseme_PP") && j["tracks"].contains("eyes_closed") && j["tracks"].contains("joy"));
  const auto anim = io::read_gltf_animation(dir / "ola.glb");
  ASSERT_TRUE(anim.has_value());
  EXPECT_EQ(anim->times.size(), j["tracks"]["viseme_PP"].size());
  EXPECT_GT(fs::file_size(dir / "ola.wav"), 20000u);
  r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' '' -o '" + (dir / "empty").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("empty"), std::string::npos) << r.output;
  r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' 'hi' --lang xx -o '" + (dir / "xx").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "xx.wav"));
}

TEST(SpeechCli, VisemesFromAnotherRigAndAVideoWithTheSound) {
  if (std::system("ffmpeg -version >/dev/null 2>&1") != 0) GTEST_SKIP() << "skipped: ffmpeg not installed (tools/setup.sh installs it)";
  const fs::path dir = test::scratch("speech_video");
  rig::write_rig(dir / "rig.glb", test::sample_rig());
  // A viseme rig: the sample face with the built-in visemes, jaw opened twice as far.
  rig::Rig v = test::sample_rig();
  v.shapes = speech::builtin_visemes(v.neutral);
  for (auto& s : v.shapes)
    if (s.name == "viseme_aa") s.D *= 2;
  rig::write_rig(dir / "visemes.glb", v);
  const auto r = test::run_cli("speak --quiet '" + (dir / "rig.glb").string() + "' 'A papa.' --visemes '" +
                               (dir / "visemes.glb").string() + "' --video -o '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig spoken = rig::read_rig(dir / "out.glb");
  const MorphTarget* aa = spoken.find("viseme_aa");
  ASSERT_NE(aa, nullptr);
  double want = 0;
  for (const auto& s : v.shapes)
    if (s.name == "viseme_aa") want = s.D.rowwise().norm().maxCoeff();
  EXPECT_NEAR(aa->D.rowwise().norm().maxCoeff(), want, 0.05 * want);  // transferred onto the same face
  const auto probe = test::run_cli_command("ffprobe -v error -show_entries format=duration -of default=nw=1:nk=1 '" +
                                           (dir / "out.mp4").string() + "'");
  const speech::Speech s = speech::synthesise("A papa.", "en-us");
  EXPECT_NEAR(std::stod(probe.output), s.duration(), 0.1);
}
