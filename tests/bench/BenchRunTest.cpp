// `thinvol bench --tiny` as a user runs it: the JSON follows issue 6's
// schema (and the ratios added since: external images, two-view frames, the
// world-in-miniature, streaming), the stress test finds no non-finite value, errors
// fall as the step shrinks, and the run leaves no validation message.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "CliTestUtil.hpp"

namespace thinvol::test {
namespace {

class BenchRun : public CliFixture {};

// The streaming part (out-of-core reading): the 10^12-voxel procedural scroll, its
// shell's bricks at level 0 and the coarsest level, read through the cache
// within its budget; no on-disk store without --zarr-dir; rendering pending.
void expectStreamingKeys(const nlohmann::json& d) {
  ASSERT_TRUE(d.contains("streaming"));
  const auto& st = d["streaming"];
  ASSERT_TRUE(st.contains("procedural")) << st.dump(2);
  const auto& p = st["procedural"];
  for (const char* key : {"open_ms", "dims", "voxels", "bytes", "levels", "shell", "level0",
                          "coarsest", "compute", "first_image", "full_resolution", "cache", "rss"})
    ASSERT_TRUE(p.contains(key)) << key << " in " << p.dump(2);
  EXPECT_GE(p["voxels"].get<double>(), 1e12);
  EXPECT_LT(p["open_ms"].get<double>(), 1000.0);
  for (const char* level : {"level0", "coarsest"})
    for (const char* key :
         {"bricks", "total_bricks", "fraction", "bytes", "need_bytes", "fraction_of_volume_bytes"})
      ASSERT_TRUE(p[level].contains(key)) << level << "." << key;
  EXPECT_GT(p["level0"]["bricks"].get<double>(), 0.0);
  EXPECT_LT(p["level0"]["fraction"].get<double>(), 1e-3);
  EXPECT_EQ(p["coarsest"]["bricks"], 1);
  for (const char* part : {"first_image", "full_resolution"})
    for (const char* key : {"bricks", "seconds", "chunks_read", "bytes_read", "need_bytes"})
      ASSERT_TRUE(p[part].contains(key)) << part << "." << key;
  const auto& full = p["full_resolution"];
  EXPECT_EQ(full["chunks_read"], full["bricks"]);  // each brick read once
  EXPECT_LE(full["bytes_read"].get<double>(), p["level0"]["bytes"].get<double>());
  EXPECT_GT(p["compute"]["ns_per_voxel"].get<double>(), 0.0);
  for (const char* key : {"budget_bytes", "high_water_bytes", "evictions"})
    ASSERT_TRUE(p["cache"].contains(key)) << key;
  EXPECT_LE(p["cache"]["high_water_bytes"].get<double>(),
            p["cache"]["budget_bytes"].get<double>() + 8.0 * (1 << 20));
  EXPECT_GT(p["rss"]["peak_bytes"].get<double>(), 0.0);
  EXPECT_TRUE(st.contains("zarr_skipped"));
  EXPECT_FALSE(st.contains("zarr"));
  ASSERT_TRUE(st["render"].is_string());
  EXPECT_GT(d["ratios"]["streaming_first_data_s"].get<double>(), 0.0);
  EXPECT_GT(d["ratios"]["streaming_full_data_s"].get<double>(), 0.0);
}

TEST_F(BenchRun, TinyRunFollowsTheSchema) {
  fs::path json = dir / "bench.json", csv = dir / "bench.csv";
  RunResult r =
      run({"bench", "--tiny", "--cases", "50", "--json", json.string(), "--csv", csv.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  // Progress on stderr, one line per step, nothing on stdout.
  EXPECT_NE(r.err.find("bench: stability: 50 cases"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  auto d = nlohmann::json::parse(slurp(json));
  for (const char* key : {"device", "sweeps", "ratios", "stability", "scaling"})
    ASSERT_TRUE(d.contains(key)) << key;
  ASSERT_TRUE(d["device"].is_string());

  const auto& st = d["stability"];
  for (const char* key : {"cases", "nonfinite", "fallbacks", "max_dir_err_rad"})
    ASSERT_TRUE(st.contains(key)) << key;
  EXPECT_EQ(st["cases"], 50);
  EXPECT_EQ(st["nonfinite"], 0) << st.dump(2);
  // The cases exercise the fallbacks of spec §2's robustness policy.
  EXPECT_GT(st["fallbacks"]["zero_area_face"].get<int>(), 0);
  EXPECT_GT(st["fallbacks"]["collinear_ring"].get<int>(), 0);

  expectStreamingKeys(d);

  if (d["device"] == "none") GTEST_SKIP() << "no Vulkan device: " << d["gpu_unavailable"];
  EXPECT_EQ(d["validation"]["warnings"], 0);
  EXPECT_EQ(d["validation"]["errors"], 0);
  // float32 frames of the GPU against the double reference.
  EXPECT_EQ(st["probe_samples"], 50 * 8);
  EXPECT_LT(st["max_dir_err_rad"].get<double>(), 1e-3);

  ASSERT_FALSE(d["sweeps"].empty());
  double rmseCoarse = -1.0, rmseFine = -1.0;
  for (const auto& row : d["sweeps"]) {
    for (const char* key : {"scene", "mode", "step_voxels", "preintegrated", "ess", "gpu_ms",
                            "frame_ms", "rmse", "psnr", "iou"})
      ASSERT_TRUE(row.contains(key)) << key << " in " << row.dump();
    EXPECT_GT(row["gpu_ms"].get<double>(), 0.0);
    EXPECT_GE(row["frame_ms"].get<double>(), row["gpu_ms"].get<double>() * 0.5);
    EXPECT_GE(row["iou"].get<double>(), 0.0);
    EXPECT_LE(row["iou"].get<double>(), 1.0);
    if (row["scene"] == "scroll" && row["mode"] == "dvr" && row["preintegrated"] == false &&
        row["ess"] == false) {
      if (row["step_voxels"] == 2.0) rmseCoarse = row["rmse"];
      if (row["step_voxels"] == 0.125) rmseFine = row["rmse"];
    }
  }
  ASSERT_GE(rmseCoarse, 0.0);
  ASSERT_GE(rmseFine, 0.0);
  EXPECT_LT(rmseFine, rmseCoarse);
  // The dvr truth of the scroll is readable at the finest step.
  EXPECT_TRUE(d["ratios"].contains("thin_over_plain"));
  EXPECT_GT(d["ratios"]["thin_over_plain"].get<double>(), 0.0);
  // Same samples per pixel: the thin pass over a flat sheet is the plain ray-cast's image.
  ASSERT_FALSE(d["thin_over_plain_detail"].empty());
  for (const auto& row : d["thin_over_plain_detail"])
    EXPECT_LT(row["image_rmse"].get<double>(), 1.0) << row.dump();
  EXPECT_FALSE(d["scaling"].empty());

  // Writing a frame into caller-owned images against the renderer's own
  // target, two views in one frame against two frames, reused frames.
  for (const char* key : {"external_over_offscreen", "two_view_over_two_frames"})
    EXPECT_GT(d["ratios"][key].get<double>(), 0.0) << key;
  const auto& ext = d["external_detail"];
  for (const char* key : {"external_frame_ms", "offscreen_frame_ms", "multiview_two_view_ms",
                          "two_one_view_frames_ms", "reused_copied_ms", "reused_drawn_ms"})
    EXPECT_GT(ext[key].get<double>(), 0.0) << key << " in " << ext.dump();
  EXPECT_EQ(ext["views"], 2);

  // The world-in-miniature on screen, off screen and behind the eyes, each
  // against the thin frame alone; each frame took its path (composited or not).
  for (const char* key :
       {"miniature_over_thin", "miniature_offscreen_over_thin", "miniature_behind_over_thin"})
    EXPECT_GT(d["ratios"][key].get<double>(), 0.0) << key;
  const auto& mini = d["miniature_detail"];
  for (const char* key :
       {"thin_gpu_ms", "miniature_gpu_ms", "offscreen_gpu_ms", "behind_gpu_ms", "thin_frame_ms",
        "miniature_frame_ms", "offscreen_frame_ms", "behind_frame_ms"}) {
    ASSERT_TRUE(mini.contains(key)) << key << " in " << mini.dump();
    EXPECT_GT(mini[key].get<double>(), 0.0) << key << " in " << mini.dump();
  }
  for (const char* key : {"views", "on_screen_composited", "offscreen_composited",
                          "behind_composited", "miniature_area_fraction"})
    ASSERT_TRUE(mini.contains(key)) << key << " in " << mini.dump();
  EXPECT_EQ(mini["views"], 2);
  EXPECT_EQ(mini["on_screen_composited"], true);
  EXPECT_EQ(mini["offscreen_composited"], false);
  EXPECT_EQ(mini["behind_composited"], false);  // wholly behind the eyes' planes
  EXPECT_GT(mini["miniature_area_fraction"].get<double>(), 0.01) << mini.dump();
  EXPECT_LT(mini["miniature_area_fraction"].get<double>(), 0.5) << mini.dump();

  // The brush evaluation (issue 4) over 10 k, 100 k and 1 M vertices.
  ASSERT_EQ(d["brush"].size(), 3u);
  EXPECT_EQ(d["brush"][2]["vertices"], 1000000);
  EXPECT_GT(d["ratios"]["brush_ms_1M"].get<double>(), 0.0);

  // The CSV has the schema's columns and one row per sweep entry.
  std::string text = slurp(csv);
  EXPECT_EQ(
      text.rfind("scene,mode,step_voxels,preintegrated,ess,gpu_ms,frame_ms,rmse,psnr,iou\n", 0),
      0u);
  EXPECT_EQ(std::size_t(std::count(text.begin(), text.end(), '\n')), d["sweeps"].size() + 1);
}

// Without GPU timestamps (as on a device that has none) the GPU-time ratios
// are listed as not measured, never as -1 / -1 = 1.
TEST_F(BenchRun, RatiosWithoutGpuTimestampsAreNotMeasured) {
  fs::path json = dir / "bench.json";
  RunResult r = run({"bench", "--tiny", "--no-gpu-timestamps", "--part",
                     "thin_over_plain,views,ess_context", "--json", json.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto d = nlohmann::json::parse(slurp(json));
  if (d["device"] == "none") GTEST_SKIP() << "no Vulkan device";
  for (const char* name : {"thin_over_plain", "multiview_over_two_pass", "ess_speedup_context"}) {
    EXPECT_FALSE(d["ratios"].contains(name)) << name << ": " << d["ratios"].dump();
    ASSERT_TRUE(d.contains("ratios_not_measured")) << d.dump();
    EXPECT_TRUE(d["ratios_not_measured"].contains(name)) << d["ratios_not_measured"].dump();
  }
  EXPECT_NE(r.err.find("not measured (no GPU timestamps)"), std::string::npos) << r.err;
  // With them, the same parts measure every ratio.
  RunResult with = run({"bench", "--tiny", "--part", "thin_over_plain,views", "--json",
                        (dir / "with.json").string()});
  ASSERT_EQ(with.code, 0) << with.err;
  auto w = nlohmann::json::parse(slurp(dir / "with.json"));
  EXPECT_GT(w["ratios"]["thin_over_plain"].get<double>(), 0.0);
  EXPECT_GT(w["ratios"]["multiview_over_two_pass"].get<double>(), 0.0);
}

TEST_F(BenchRun, StreamingPartAlone) {
  fs::path json = dir / "streaming.json";
  RunResult r = run({"bench", "--tiny", "--part", "streaming", "--json", json.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("bench: streaming procedural: first image data"), std::string::npos)
      << r.err;
  auto d = nlohmann::json::parse(slurp(json));
  expectStreamingKeys(d);
  // Only that part ran.
  EXPECT_FALSE(d.contains("sweeps"));
  EXPECT_FALSE(d.contains("stability"));
  EXPECT_EQ(d["parts"], nlohmann::json::array({"streaming"}));
}

TEST_F(BenchRun, UnknownPartIsAnError) {
  RunResult r = run({"bench", "--tiny", "--part", "nonsense", "--json", (dir / "b.json").string()});
  expectOneErrorLine(r, "--part", "unknown part nonsense");
  EXPECT_FALSE(fs::exists(dir / "b.json"));
}

TEST_F(BenchRun, JsonIsRequired) {
  EXPECT_EQ(run({"bench", "--tiny"}).code, 2);
}

TEST_F(BenchRun, QuickAndTinyTogetherIsAnError) {
  RunResult r = run({"bench", "--quick", "--tiny", "--json", (dir / "b.json").string()});
  expectOneErrorLine(r, "--tiny", "cannot be combined");
  EXPECT_FALSE(fs::exists(dir / "b.json"));
}

}  // namespace
}  // namespace thinvol::test
