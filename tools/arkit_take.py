#!/usr/bin/env python3
"""Writes a small Live Link Face-style take (CSV) for the tests and docs: 2 s at 60 fps, a blink,
a smile, the jaw opening and closing, and a glance; the header Live Link Face writes (Timecode,
BlendShapeCount, the 52 ARKit names capitalised, then the head and eye angles, which facerig skips).

usage: tools/arkit_take.py OUT.csv   (tests/data/arkit-take.csv was made so)
"""
import math, sys

NAMES = ("eyeBlinkLeft eyeLookDownLeft eyeLookInLeft eyeLookOutLeft eyeLookUpLeft eyeSquintLeft eyeWideLeft "
         "eyeBlinkRight eyeLookDownRight eyeLookInRight eyeLookOutRight eyeLookUpRight eyeSquintRight eyeWideRight "
         "jawForward jawLeft jawRight jawOpen mouthClose mouthFunnel mouthPucker mouthLeft mouthRight mouthSmileLeft "
         "mouthSmileRight mouthFrownLeft mouthFrownRight mouthDimpleLeft mouthDimpleRight mouthStretchLeft "
         "mouthStretchRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthPressLeft "
         "mouthPressRight mouthLowerDownLeft mouthLowerDownRight mouthUpperUpLeft mouthUpperUpRight browDownLeft "
         "browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft cheekSquintRight "
         "noseSneerLeft noseSneerRight tongueOut").split()
EXTRA = "HeadYaw HeadPitch HeadRoll LeftEyeYaw LeftEyePitch LeftEyeRoll RightEyeYaw RightEyePitch RightEyeRoll".split()


def bump(t, centre, width):
    return max(0.0, 1.0 - abs(t - centre) / width)


def main():
    out = sys.argv[1]
    fps, frames = 60, 120
    rows = ["Timecode,BlendShapeCount," + ",".join(n[0].upper() + n[1:] for n in NAMES + EXTRA)]
    for f in range(frames + 1):
        t = f / fps
        w = dict.fromkeys(NAMES, 0.0)
        w["eyeBlinkLeft"] = w["eyeBlinkRight"] = bump(t, 0.4, 0.12)
        w["mouthSmileLeft"] = w["mouthSmileRight"] = 0.8 * bump(t, 1.0, 0.5)
        w["jawOpen"] = 0.6 * math.sin(math.pi * t / 2.0) ** 2
        w["eyeLookOutLeft"] = w["eyeLookInRight"] = 0.5 * bump(t, 1.6, 0.3)
        s = 10 * 3600 + f // fps
        stamp = f"{s // 3600:02d}:{s // 60 % 60:02d}:{s % 60:02d}:{f % fps:02d}.000"
        rows.append(stamp + f",{len(NAMES) + len(EXTRA)}," + ",".join(f"{w[n]:.4f}" for n in NAMES) +
                    "," + ",".join("0.0000" for _ in EXTRA))
    open(out, "w").write("\n".join(rows) + "\n")


main()
