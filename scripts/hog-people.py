#!/usr/bin/python3
"""OpenCV's HOG people detector on the real footage: is it a plate-free person box?

A person box in every camera would bound the model-seeded segmentation
(include/kcgmm/carve/seeded_segmentation.hpp) without a plate. OpenCV ships one
detector with built-in weights (cv2.HOGDescriptor_getDefaultPeopleDetector, a
linear SVM trained on upright pedestrians). This script runs it on every 10th
frame of each video (scaled to 640 px on the long side, winStride 4, padding 8,
scale 1.05), prints the boxes with their scores, and writes the frames with the
boxes drawn to OUT/cam<k>_<frame>.png for looking at.

  /usr/bin/python3 scripts/hog-people.py --out OUT [--videos data/real-footage] [--every 10] [--last 40]

Needs python3-opencv (apt-get install python3-opencv; not a dependency of the
project: docs/footage.md says what it found).
"""
import argparse
import glob
import os
import sys

try:
    import cv2
except ImportError:
    sys.exit("hog-people.py needs python3-opencv: apt-get install python3-opencv")
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--videos", default=os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                                     "data", "real-footage"))
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--last", type=int, default=40)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    hog = cv2.HOGDescriptor()
    hog.setSVMDetector(cv2.HOGDescriptor_getDefaultPeopleDetector())
    videos = sorted(glob.glob(os.path.join(a.videos, "*.mp4")))
    if not videos:
        sys.exit(f"{a.videos}: no .mp4 videos")
    for path in videos:
        cam = os.path.splitext(os.path.basename(path))[0]
        cap = cv2.VideoCapture(path)
        k = 0
        while k <= a.last:
            ok, frame = cap.read()
            if not ok:
                break
            if k % a.every == 0:
                s = 640 / max(frame.shape[:2])
                small = cv2.resize(frame, None, fx=s, fy=s)
                rects, weights = hog.detectMultiScale(small, winStride=(4, 4), padding=(8, 8), scale=1.05)
                for (x, y, w, h), score in zip(rects, np.ravel(weights)):
                    cv2.rectangle(small, (x, y), (x + w, y + h), (0, 0, 255), 2)
                    cv2.putText(small, f"{score:.2f}", (x, y + 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 255))
                boxes = ", ".join(f"({x},{y},{w}x{h}) {score:.2f}" for (x, y, w, h), score in zip(rects, np.ravel(weights)))
                print(f"{cam} frame {k}: {len(rects)} boxes {boxes}")
                cv2.imwrite(os.path.join(a.out, f"{cam}_{k:03d}.png"), small)
            k += 1


if __name__ == "__main__":
    main()
