// The ant task's replay player for the evorobo report: draws one frame of the trace that
// evorobo.tasks.ant.replay recorded. The report's replay.js calls it through
// window.evoroboPlayers[kind](data, ctx, W, H) -> {frames, fps, draw(i), label(i)}.
"use strict";

(function () {
  function antPlayer(d, ctx, W, H) {
    const rows = d.grid.length, cols = d.grid[0].length;
    const cell = Math.floor(Math.min(W / cols, H / rows));
    const ox = Math.floor((W - cell * cols) / 2), oy = Math.floor((H - cell * rows) / 2);
    const n = d.row.length;
    const eatenAt = new Map(); // cell -> first step the ant stood on it (food cells only)
    for (let t = 0; t < n; t++) {
      const k = d.row[t] * cols + d.col[t];
      if (d.grid[d.row[t]][d.col[t]] === "#" && !eatenAt.has(k)) eatenAt.set(k, t);
    }
    return {
      frames: n,
      fps: 60,
      label: (i) => `step ${i} / ${n - 1}, food ${d.eaten[i]} / ${d.food}`,
      draw(i) {
        ctx.fillStyle = "#fbfbf7";
        ctx.fillRect(0, 0, W, H);
        ctx.strokeStyle = "#ececec";
        ctx.strokeRect(ox, oy, cell * cols, cell * rows);
        for (let r = 0; r < rows; r++) {
          const line = d.grid[r];
          for (let c = 0; c < cols; c++) {
            if (line[c] !== "#") continue;
            const at = eatenAt.get(r * cols + c);
            ctx.fillStyle = at !== undefined && at <= i ? "#b7e3b0" : "#3a3a3a";
            ctx.fillRect(ox + c * cell + 0.5, oy + r * cell + 0.5, cell - 1, cell - 1);
          }
        }
        ctx.strokeStyle = "rgba(220,60,40,0.55)";
        ctx.lineWidth = Math.max(1, cell / 5);
        ctx.beginPath();
        for (let t = 0; t <= i; t++) {
          const x = ox + (d.col[t] + 0.5) * cell, y = oy + (d.row[t] + 0.5) * cell;
          const jump = t === 0 || Math.abs(d.col[t] - d.col[t - 1]) > 1 ||
            Math.abs(d.row[t] - d.row[t - 1]) > 1;
          if (jump) ctx.moveTo(x, y); else ctx.lineTo(x, y);
        }
        ctx.stroke();
        const x = ox + (d.col[i] + 0.5) * cell, y = oy + (d.row[i] + 0.5) * cell;
        const a = [0, Math.PI / 2, Math.PI, -Math.PI / 2][d.heading[i]];
        const s = Math.max(3, cell * 0.9);
        ctx.fillStyle = "#d62728";
        ctx.beginPath();
        ctx.moveTo(x + s * Math.cos(a), y + s * Math.sin(a));
        ctx.lineTo(x + 0.6 * s * Math.cos(a + 2.4), y + 0.6 * s * Math.sin(a + 2.4));
        ctx.lineTo(x + 0.6 * s * Math.cos(a - 2.4), y + 0.6 * s * Math.sin(a - 2.4));
        ctx.closePath();
        ctx.fill();
      },
    };
  }

  (window.evoroboPlayers = window.evoroboPlayers || {}).ant = antPlayer;
})();
