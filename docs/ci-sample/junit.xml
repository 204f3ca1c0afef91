<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="sample" tests="3" failures="1" errors="1" time="2.449">
  <testsuite name="sample" tests="3" failures="1" errors="1" skipped="0" time="2.449" timestamp="2026-12-17T09:02:31">
    <testcase name="default_scene" classname="voltex.regress.sample" time="1.875">
      <failure message="734 pixel(s) (0.2800%) over max-diff 12, max 50, PSNR 45.4 dB (tolerance psnr &gt;= 45)">scene: assets/scenes/default.json
golden: build/ci-sample/default_scene_altered.png
expected 512x512, actual 512x512
PSNR 45.4 dB, RMSE 1.373, SSIM 0.9996
max |difference| 50 (R 38, G 50, B 40)
mean signed difference, actual - expected: R -0.09338, G -0.09507, B -0.09488
pixels over max-diff: 734 of 262144 (fraction 0.0028)
tolerance: max-diff 12, max-fraction 0, psnr &gt;= 45 dB
bricks: 1, from the cache: 1
wrote: build/ci-sample/diffs/default_scene.diff.png
wrote: build/ci-sample/diffs/default_scene.actual.png
</failure>
    </testcase>
    <testcase name="default_scene_rgba8_256" classname="voltex.regress.sample" time="0.382">
      <system-out>identical (256x256)
scene: assets/scenes/default.json
golden: build/ci-sample/default_scene_rgba8_256.png
expected 256x256, actual 256x256
PSNR inf, RMSE 0, SSIM 1.0000
max |difference| 0 (R 0, G 0, B 0)
mean signed difference, actual - expected: R 0, G 0, B 0
pixels over max-diff: 0 of 65536 (fraction 0)
tolerance: max-diff 0, max-fraction 0, psnr &gt;= 45 dB
bricks: 1, from the cache: 1
</system-out>
    </testcase>
    <testcase name="missing_scene" classname="voltex.regress.sample" time="0.010">
      <error message="build/ci-sample/no_such_scene.json: cannot open scene file">scene: build/ci-sample/no_such_scene.json
golden: build/ci-sample/default_scene_altered.png
</error>
    </testcase>
  </testsuite>
</testsuites>
