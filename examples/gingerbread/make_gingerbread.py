"""Paint gingerbread.png: a textured bitmap character with alpha (the bitmap example's input).

Its extra poses are made by ARAP deformation of this one image (paper §3.2), and in-betweens
blend the poses' textures with the sharpened texture weights (σ).

    python examples/gingerbread/make_gingerbread.py   # writes examples/gingerbread/gingerbread.png
"""

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFilter

W, H = 256, 320
DOUGH, DARK, ICING = (196, 120, 60, 255), (150, 82, 35, 255), (250, 246, 235, 255)


def silhouette(draw, fill, grow=0):
    g = grow
    draw.ellipse([88 - g, 14 - g, 168 + g, 94 + g], fill=fill)                     # head
    draw.rounded_rectangle([84 - g, 84 - g, 172 + g, 214 + g], 34 + g, fill=fill)  # body
    draw.line([(100, 118), (28, 150)], fill=fill, width=40 + 2 * g)                # arms
    draw.line([(156, 118), (228, 150)], fill=fill, width=40 + 2 * g)
    for x in (28, 228):
        draw.ellipse([x - 20 - g, 130 - g, x + 20 + g, 170 + g], fill=fill)
    draw.line([(110, 200), (82, 290)], fill=fill, width=44 + 2 * g)                # legs
    draw.line([(146, 200), (174, 290)], fill=fill, width=44 + 2 * g)
    for x in (82, 174):
        draw.ellipse([x - 22 - g, 268 - g, x + 22 + g, 312 + g], fill=fill)


def paint() -> Image.Image:
    img = Image.new("RGBA", (W, H), (0, 0, 0, 0))
    silhouette(ImageDraw.Draw(img), DARK, grow=3)
    inner = Image.new("RGBA", (W, H), (0, 0, 0, 0))
    silhouette(ImageDraw.Draw(inner), DOUGH)
    # baked texture: a soft vertical gradient and speckles
    rng = np.random.default_rng(3)
    arr = np.asarray(inner).astype(float)
    shade = np.linspace(1.08, 0.9, H)[:, None, None]
    arr[..., :3] *= shade
    speck = rng.random((H, W)) < 0.02
    arr[speck, :3] *= 0.75
    inner = Image.fromarray(np.clip(arr, 0, 255).astype(np.uint8))
    img.alpha_composite(inner)
    d = ImageDraw.Draw(img)
    for cx in (112, 144):                                   # eyes
        d.ellipse([cx - 7, 44, cx + 7, 58], fill=(40, 25, 20, 255))
    d.arc([106, 50, 150, 80], 20, 160, fill=ICING, width=4)  # smile
    for cy in (120, 150, 180):                              # buttons
        d.ellipse([120, cy - 8, 136, cy + 8], fill=(200, 30, 40, 255))
    for x0, x1 in ((16, 52), (204, 240)):                    # icing zigzags on the hands
        pts = [(x, 140 + (8 if i % 2 else -8)) for i, x in enumerate(np.linspace(x0, x1, 7))]
        d.line(pts, fill=ICING, width=3)
    for x in (82, 174):
        pts = [(x - 18 + 6 * i, 288 + (6 if i % 2 else -6)) for i in range(7)]
        d.line(pts, fill=ICING, width=3)
    alpha = img.getchannel("A").filter(ImageFilter.GaussianBlur(0.7))  # anti-aliased edge
    img.putalpha(alpha)
    return img


if __name__ == "__main__":
    target = Path(__file__).with_name("gingerbread.png")
    paint().save(target, optimize=True)
    print(f"wrote {target}")
