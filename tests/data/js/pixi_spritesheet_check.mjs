// Parse a spritesheet JSON with PixiJS's own Spritesheet and print what it understood, as JSON:
// for every texture its frame, orig, trim and anchor, and every animation's texture names.
import fs from 'node:fs';
globalThis.navigator = { userAgent: 'node' };
const { Spritesheet, Texture, TextureSource } = await import('pixi.js');
const data = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const source = new TextureSource({ width: data.meta.size.w, height: data.meta.size.h });
const sheet = new Spritesheet(new Texture({ source }), data);
sheet.parseSync();
const rect = (r) => (r ? { x: r.x, y: r.y, w: r.width, h: r.height } : null);
const textures = {};
for (const [name, t] of Object.entries(sheet.textures)) {
  textures[name] = {
    frame: rect(t.frame), orig: { w: t.orig.width, h: t.orig.height }, trim: rect(t.trim),
    anchor: t.defaultAnchor ? { x: t.defaultAnchor.x, y: t.defaultAnchor.y } : null,
  };
}
const animations = {};
for (const [name, list] of Object.entries(sheet.animations)) {
  animations[name] = list.map((t) => Object.keys(sheet.textures).find((k) => sheet.textures[k] === t));
}
console.log(JSON.stringify({ textures, animations }));
