const step = Math.round(slider.value);
const i = step - first;
const d = source.data;
const [px, py, pt] = pose_columns;  // the pose's columns, as core's Truth names them
for (const s of spans) s.location = step;
if (has_pose) {
  pose.data = {x: [d[px][i]], y: [d[py][i]], angle: [d[pt][i] - Math.PI / 2]};
}
const n = d[Object.keys(d)[0]].length;
const lo = Math.max(0, i - around), hi = Math.min(n - 1, i + around);
const show = (name, v) => {
  if (v === undefined || v === null) return '';
  const l = labels[name];
  if (l) { const k = v - l.low; return (k >= 0 && k < l.labels.length) ? l.labels[k] : String(v); }
  if (Number.isInteger(v)) return String(v);
  return Number(v).toPrecision(4);
};
const t = step * dt;
const clock = Math.floor(t / 60) + ' min ' + (t % 60).toFixed(1) + ' s';
let h = '<div class="af-cursor"><b>step ' + step.toLocaleString('en') + '</b> (' + clock + ')';
if (has_pose) {
  h += ' &middot; pose x ' + d[px][i].toFixed(3) + ' m, y ' + d[py][i].toFixed(3) +
       ' m, heading ' + (d[pt][i] * 180 / Math.PI).toFixed(0) + '&deg;';
}
h += '</div><div style="overflow:auto;max-height:420px;max-width:' + width + 'px">' +
     '<table class="af-trace">' +
     '<tr><th>series</th>';
const cell = (tag, j, text) =>
  '<' + tag + (j === i ? ' class="now">' : '>') + text + '</' + tag + '>';
for (let j = lo; j <= hi; j++) h += cell('th', j, first + j);
h += '</tr>';
for (const name of Object.keys(d)) {
  h += '<tr><td>' + name + '</td>';
  for (let j = lo; j <= hi; j++) h += cell('td', j, show(name, d[name][j]));
  h += '</tr>';
}
div.text = css + h + '</table></div>';
