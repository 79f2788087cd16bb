// The modular task's replay player for the evorobo report: draws one frame of the trace that
// evorobo.tasks.modular.replay recorded. The report's replay.js calls it through
// window.evoroboPlayers[kind](data, ctx, W, H) -> {frames, fps, draw(i), label(i)}.
"use strict";

(function () {
  function modularPlayer(d, ctx, W, H) {
    const n = d.frames.length, az = -2.0, el = 0.45; // camera on the -y side: +x to the right
    const v = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
    const u = [-Math.sin(az), Math.cos(az), 0];
    const w = [-Math.sin(el) * Math.cos(az), -Math.sin(el) * Math.sin(az), Math.cos(el)];
    const light = [0.4, -0.3, 0.87];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let ext = 0.3;
    for (const row of d.frames[0]) ext = Math.max(ext, 3 * Math.hypot(row[0] - d.frames[0][0][0],
      row[1] - d.frames[0][0][1]) + 0.3);
    const scale = Math.min(W, H) / ext;
    const box = (p, R, size, color, faces) => {
      const corner = (sx, sy, sz) => {
        const l = [sx * size[0], sy * size[1], sz * size[2]];
        return [p[0] + R[0] * l[0] + R[1] * l[1] + R[2] * l[2],
          p[1] + R[3] * l[0] + R[4] * l[1] + R[5] * l[2],
          p[2] + R[6] * l[0] + R[7] * l[1] + R[8] * l[2]];
      };
      for (let ax = 0; ax < 3; ax++) {
        for (const sg of [-1, 1]) {
          const nl = [0, 0, 0];
          nl[ax] = sg;
          const nw = [R[0] * nl[0] + R[1] * nl[1] + R[2] * nl[2],
            R[3] * nl[0] + R[4] * nl[1] + R[5] * nl[2], R[6] * nl[0] + R[7] * nl[1] + R[8] * nl[2]];
          if (dot(nw, v) <= 0) continue; // faces away from the camera
          const q = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([a, b]) => {
            const c = [0, 0, 0];
            c[ax] = sg;
            c[(ax + 1) % 3] = a;
            c[(ax + 2) % 3] = b;
            return corner(c[0], c[1], c[2]);
          });
          const cen = q.reduce((s, c) => [s[0] + c[0] / 4, s[1] + c[1] / 4, s[2] + c[2] / 4],
            [0, 0, 0]);
          faces.push({ q, depth: dot(cen, v), shade: 0.55 + 0.45 * Math.max(0, dot(nw, light)),
            color });
        }
      }
    };
    return {
      frames: n,
      fps: 25,
      label: (i) => `t = ${(i * d.dt).toFixed(2)} s${i * d.dt < d.settle ? " (settling)" : ""}`,
      draw(i) {
        const f = d.frames[i];
        let cx = 0, cy = 0;
        for (const row of f) { cx += row[0] / f.length; cy += row[1] / f.length; }
        const c = [cx, cy, 0.05];
        const P = (p) => {
          const q = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
          return [W / 2 + scale * dot(q, u), H * 0.6 - scale * dot(q, w)];
        };
        ctx.fillStyle = "#eef1f4";
        ctx.fillRect(0, 0, W, H);
        ctx.strokeStyle = "#cfd6dc";
        ctx.lineWidth = 1;
        const g = 0.1, x0 = Math.floor((cx - ext) / g) * g, y0 = Math.floor((cy - ext) / g) * g;
        ctx.beginPath();
        for (let k = 0; k <= 2 * ext / g + 1; k++) {
          let a = P([x0 + k * g, y0, 0]), b = P([x0 + k * g, y0 + 2 * ext + g, 0]);
          ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
          a = P([x0, y0 + k * g, 0]); b = P([x0 + 2 * ext + g, y0 + k * g, 0]);
          ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
        }
        ctx.stroke();
        // The stairs first, then the robot's faces far to near (the robot is never behind a step
        // as seen from this camera, and sorting big step faces with small cubes would fail).
        const steps = [], faces = [];
        for (const s of d.static) box(s.slice(0, 3), s.slice(3, 12), s.slice(12, 15), [150, 150,
          150], steps);
        f.forEach((row, k) => box(row.slice(0, 3), row.slice(3, 12), d.size[k],
          d.root.includes(k) ? [50, 110, 215] : [217, 140, 50], faces));
        steps.sort((a, b) => a.depth - b.depth);
        faces.sort((a, b) => a.depth - b.depth);
        for (const fc of steps.concat(faces)) {
          const [r, gg, b] = fc.color.map((x) => Math.round(x * fc.shade));
          ctx.fillStyle = `rgb(${r},${gg},${b})`;
          ctx.strokeStyle = "rgba(0,0,0,0.35)";
          ctx.beginPath();
          fc.q.forEach((p, k) => { const s = P(p); if (k) ctx.lineTo(s[0], s[1]); else ctx.moveTo(s[0], s[1]); });
          ctx.closePath();
          ctx.fill();
          ctx.stroke();
        }
      },
    };
  }

  (window.evoroboPlayers = window.evoroboPlayers || {}).modular = modularPlayer;
})();
