"""SAM / MobileSAM / EfficientSAM ONNX: an image encoder once, a prompt decoder per object.

Encoder: ``input_image`` [1,3,1024,1024] -- the photo resized so its long side is 1024,
ImageNet mean/std in 0-255 units, zero-padded bottom/right -> ``image_embeddings``.
Decoder (SAM export): ``image_embeddings``, ``point_coords`` [1,N,2] in the 1024 frame,
``point_labels`` [1,N] (1 object, 0 background, 2/3 box corners, -1 padding),
``mask_input`` [1,1,256,256], ``has_mask_input`` [1], ``orig_im_size`` [2] (H, W) ->
``masks`` (logits at the photo's size, > 0 = object) and ``iou_predictions``.
EfficientSAM exports name the prompts ``batched_point_coords`` [1,1,N,2] /
``batched_point_labels`` [1,1,N].
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError
from .onnx_models import input_names, load_session

__all__ = ["SamModel", "SAM_SIDE"]

SAM_SIDE = 1024
_MEAN = np.array([123.675, 116.28, 103.53], np.float32)
_STD = np.array([58.395, 57.12, 57.375], np.float32)


class SamModel:
    def __init__(self, encoder: str | Path, decoder: str | Path):
        self.encoder_path, self.decoder_path = Path(encoder), Path(decoder)
        self.encoder = load_session(encoder, "SAM encoder")
        self.decoder = load_session(
            decoder, "SAM decoder",
            needs=({"image_embeddings", "point_coords", "point_labels"},
                   {"image_embeddings", "batched_point_coords", "batched_point_labels"}),
        )
        self.enc_input = input_names(self.encoder)[0]
        self.dec_inputs = set(input_names(self.decoder))
        self.efficient = "batched_point_coords" in self.dec_inputs
        self._emb = None
        self._scale = 1.0
        self._hw = (0, 0)
        self.name = self.decoder_path.name

    def set_image(self, rgb: np.ndarray) -> None:
        import cv2

        h, w = rgb.shape[:2]
        s = SAM_SIDE / max(h, w)
        nh, nw = max(1, int(round(h * s))), max(1, int(round(w * s)))
        x = (cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_LINEAR).astype(np.float32) - _MEAN) / _STD
        pad = np.zeros((SAM_SIDE, SAM_SIDE, 3), np.float32)
        pad[:nh, :nw] = x
        inp = np.ascontiguousarray(pad.transpose(2, 0, 1)[None])
        try:
            self._emb = self.encoder.run(None, {self.enc_input: inp})[0]
        except Exception as e:
            raise InputFileError(self.encoder_path, f"SAM encoder failed ({str(e).splitlines()[0][:200]})") from None
        self._scale, self._hw = s, (h, w)

    def predict(self, box=None, point=None) -> tuple[np.ndarray, float]:
        """(HxW bool mask, predicted IoU) for a box (x0, y0, x1, y1) and/or a point (x, y)."""
        if self._emb is None:
            raise RuntimeError("call set_image first")
        h, w = self._hw
        coords, labels = [], []
        if point is not None:
            coords.append(point)
            labels.append(1)
        if box is not None:
            coords += [(box[0], box[1]), (box[2], box[3])]
            labels += [2, 3]
        else:
            coords.append((0.0, 0.0))  # the SAM export expects a padding point without a box
            labels.append(-1)
        pc = np.array(coords, np.float32)[None] * self._scale
        pl = np.array(labels, np.float32)[None]
        feeds = {"image_embeddings": self._emb}
        if self.efficient:
            feeds["batched_point_coords"] = pc[:, None]
            feeds["batched_point_labels"] = pl[:, None]
        else:
            feeds["point_coords"] = pc
            feeds["point_labels"] = pl
        if "mask_input" in self.dec_inputs:
            feeds["mask_input"] = np.zeros((1, 1, 256, 256), np.float32)
        if "has_mask_input" in self.dec_inputs:
            feeds["has_mask_input"] = np.zeros(1, np.float32)
        if "orig_im_size" in self.dec_inputs:
            feeds["orig_im_size"] = np.array([h, w], np.float32)
        try:
            outs = self.decoder.run(None, feeds)
        except Exception as e:
            raise InputFileError(self.decoder_path, f"SAM decoder failed ({str(e).splitlines()[0][:200]})") from None
        names = [o.name for o in self.decoder.get_outputs()]
        by_name = dict(zip(names, outs))
        mask_key = next((n for n in names if "mask" in n and "low" not in n), names[0])
        logits = np.asarray(by_name[mask_key], np.float32)
        while logits.ndim > 3:
            logits = logits[0]
        if logits.ndim == 2:
            logits = logits[None]
        iou = by_name.get("iou_predictions")
        iou = np.asarray(iou, np.float32).reshape(-1) if iou is not None else np.ones(len(logits), np.float32)
        k = int(np.argmax(iou[: len(logits)])) if len(iou) else 0
        m = logits[k]
        if m.shape != (h, w):
            import cv2

            m = cv2.resize(m, (w, h), interpolation=cv2.INTER_LINEAR)
        return m > 0, float(np.clip(iou[k] if len(iou) else 1.0, 0.0, 1.0))
