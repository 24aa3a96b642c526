import fs from 'node:fs';
globalThis.navigator = { userAgent: 'node' };
const { Spritesheet, Texture, TextureSource } = await import('pixi.js');
const data = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const source = new TextureSource({ width: data.meta.size.w, height: data.meta.size.h });
const sheet = new Spritesheet(new Texture({ source }), data);
sheet.parseSync();
const names = Object.keys(sheet.textures);
const t0 = sheet.textures[names[0]];
console.log(JSON.stringify({
  frames: names.length,
  animation: sheet.animations[Object.keys(data.animations)[0]].length,
  frame0: { x: t0.frame.x, y: t0.frame.y, w: t0.frame.width, h: t0.frame.height },
  orig0: { w: t0.orig.width, h: t0.orig.height },
  trim0: t0.trim ? { x: t0.trim.x, y: t0.trim.y, w: t0.trim.width, h: t0.trim.height } : null,
  anchor0: t0.defaultAnchor ? { x: t0.defaultAnchor.x, y: t0.defaultAnchor.y } : null,
}));
