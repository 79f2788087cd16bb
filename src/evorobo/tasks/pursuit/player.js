// The pursuit task's replay player for the evorobo report: draws one frame of the trace that
// evorobo.tasks.pursuit.replay recorded. The report's replay.js calls it through
// window.evoroboPlayers[kind](data, ctx, W, H) -> {frames, fps, draw(i), label(i)}.
"use strict";

(function () {
  const TAU = 2 * Math.PI;

  function pursuitPlayer(d, ctx, W, H) {
    const n = d.t.length, side = d.side, pad = 10;
    const s = (Math.min(W, H) - 2 * pad) / side;
    const X = (x) => W / 2 + x * s, Y = (y) => H / 2 - y * s; // y up, counter-clockwise angles
    const rad = Math.PI / 180, m = d.morph.map((v) => v * rad), reach = 1.5 * side; // unlimited range: to the walls
    function cone(x, y, pos, axis, width, on) {
      const px = x + d.sensor_radius * Math.cos(pos), py = y + d.sensor_radius * Math.sin(pos);
      ctx.fillStyle = on ? "rgba(255,160,0,0.35)" : "rgba(60,120,220,0.12)";
      ctx.strokeStyle = on ? "rgba(230,120,0,0.9)" : "rgba(60,120,220,0.5)";
      ctx.beginPath();
      ctx.moveTo(X(px), Y(py));
      const a0 = axis - width / 2, a1 = axis + width / 2;
      for (let k = 0; k <= 16; k++) {
        const a = a0 + (a1 - a0) * k / 16;
        ctx.lineTo(X(px + reach * Math.cos(a)), Y(py + reach * Math.sin(a)));
      }
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
    }
    function disc(x, y, color) {
      ctx.fillStyle = color;
      ctx.beginPath();
      ctx.arc(X(x), Y(y), Math.max(3, d.radius * s), 0, TAU);
      ctx.fill();
    }
    function trail(xs, ys, i, color) {
      ctx.strokeStyle = color;
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let t = Math.max(0, i - 150); t <= i; t++) {
        if (t === Math.max(0, i - 150)) ctx.moveTo(X(xs[t]), Y(ys[t]));
        else ctx.lineTo(X(xs[t]), Y(ys[t]));
      }
      ctx.stroke();
    }
    return {
      frames: n,
      fps: 40,
      label: (i) => `t = ${d.t[i].toFixed(1)} s, distance ${Math.hypot(d.rx[i] - d.tx[i],
        d.ry[i] - d.ty[i]).toFixed(2)} m, ${d.actions[d.action[i]]}`,
      draw(i) {
        ctx.fillStyle = "#fff";
        ctx.fillRect(0, 0, W, H);
        ctx.save();
        ctx.beginPath();
        ctx.rect(X(-side / 2), Y(side / 2), side * s, side * s);
        ctx.clip();
        ctx.fillStyle = "#f7f7f2";
        ctx.fillRect(X(-side / 2), Y(side / 2), side * s, side * s);
        const th = d.th[i];
        const rl = d.sensor_axis === "radial" ? m[0] : 0, rr = d.sensor_axis === "radial" ? m[3] : 0;
        cone(d.rx[i], d.ry[i], th + m[0], th + rl + m[2], m[1], d.left[i]);
        cone(d.rx[i], d.ry[i], th - m[3], th - rr - m[5], m[4], d.right[i]);
        ctx.setLineDash([4, 4]);
        ctx.strokeStyle = "#2ca02c";
        ctx.beginPath();
        ctx.arc(X(d.tx[i]), Y(d.ty[i]), d.distance * s, 0, TAU);
        ctx.stroke();
        ctx.setLineDash([]);
        trail(d.tx, d.ty, i, "rgba(44,160,44,0.5)");
        trail(d.rx, d.ry, i, "rgba(31,119,180,0.5)");
        disc(d.tx[i], d.ty[i], "#2ca02c");
        disc(d.rx[i], d.ry[i], "#1f77b4");
        ctx.strokeStyle = "#000";
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.moveTo(X(d.rx[i]), Y(d.ry[i]));
        ctx.lineTo(X(d.rx[i] + 2 * d.radius * Math.cos(th)), Y(d.ry[i] + 2 * d.radius *
          Math.sin(th)));
        ctx.stroke();
        ctx.restore();
        ctx.strokeStyle = "#555";
        ctx.lineWidth = 2;
        ctx.strokeRect(X(-side / 2), Y(side / 2), side * s, side * s);
      },
    };
  }

  (window.evoroboPlayers = window.evoroboPlayers || {}).pursuit = pursuitPlayer;
})();
