// Drives one `mechsynth view` page in Debian's Chromium through
// playwright-core (pinned in package-lock.json; it downloads no browser) as a
// user would: it plays, space pauses and resumes, 4x runs about four times
// as fast as 1x, the scrub slider moves the mechanism to the instant it
// names (each panel's output marker on the engine's position there), reset goes back
// to the start, the velocity and trace toggles add and remove what they
// name, and the frame exports as SVG; no console error, no request.
//   node view_interaction.mjs PAGE.html
import { chromium } from "playwright-core";

const page_path = process.argv[2];
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const context = await browser.newContext({ acceptDownloads: true });
  const page = await context.newPage();
  const errors = [], requests = [];
  page.on("console", m => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", e => errors.push(String(e)));
  page.on("request", r => { if (!r.url().startsWith("file://") && !r.url().startsWith("blob:")) requests.push(r.url()); });
  await page.goto("file://" + page_path);
  const time = async () => Number((await page.textContent("#readout")).match(/t = ([0-9.]+)/)[1]);
  // the play clock (seconds of simulated time played, before it wraps around the span)
  const clock = () => page.evaluate(() => clock);
  const advance = async ms => { const a = await clock(); await page.waitForTimeout(ms); return (await clock()) - a; };
  const window_ms = 600;
  check((await advance(window_ms)) > 0, "it plays as it opens");
  await page.keyboard.press("Space");
  check((await page.textContent("#play")) === "play", "space pauses (the button offers play)");
  check((await advance(300)) === 0, "paused, the clock stands");
  await page.keyboard.press("Space");
  const one = await advance(window_ms);
  await page.selectOption("#speed", "4");
  const four = await advance(window_ms);
  check(four / one > 2.5 && four / one < 6, `4x runs about four times 1x (measured ${four / one})`);
  // scrub to the middle: paused there, the marker on the engine's position at that sample
  // every panel (a synthesis's solutions side by side) at that one instant, read before any
  // frame could draw it: the scrub itself redraws
  const at = await page.evaluate(() => {
    const e = document.querySelector("#scrub");
    e.value = 500;
    e.dispatchEvent(new Event("input"));
    const t = start + 0.5 * length, off = panels.map(P => {
      const f = P.sampleAt(t), m = P.stage.querySelector("circle.output"), want = P.px(P.outputAt(0, f));
      return Math.hypot(Number(m.getAttribute("cx")) - want[0], Number(m.getAttribute("cy")) - want[1]);
    });
    return { t, px: Math.max(...off), panels: panels.length, playing: document.querySelector("#play").textContent };
  });
  await page.waitForTimeout(150);
  check(at.playing === "play", "the scrub pauses");
  check(Math.abs((await time()) - at.t) < 1e-3, "the read-out names the scrubbed instant");
  check(at.px < 1, `each of ${at.panels} panels' markers on the engine's position (${at.px} px)`);
  await page.click("#reset");
  await page.waitForTimeout(150);
  check(Math.abs((await time()) - (await page.evaluate(() => start))) < 1e-9, "reset goes back to the start");
  await page.check("#vel");
  await page.waitForTimeout(150);
  check((await page.$$("line.velocity")).length > 0, "the velocity toggle draws arrows");
  const traces = (await page.$$(".stage polyline")).length;
  await page.uncheck(".traces input >> nth=0");
  await page.waitForTimeout(150);
  check((await page.$$(".stage polyline")).length === traces - 1, "a trace's toggle removes it");
  const download = page.waitForEvent("download");
  await page.click("#svg");
  const svg = await (await download).createReadStream();
  let text = "";
  for await (const chunk of svg) text += chunk;
  check(text.startsWith("<svg") && text.includes("circle"), "the frame exports as SVG");
  check(errors.length === 0, `no console error (${errors.join("; ")})`);
  check(requests.length === 0, `no request (${requests.join(", ")})`);
  console.log(JSON.stringify({ page: page_path, one_x: one, four_x: four, panels: at.panels, scrub_px: at.px, failures }));
} finally {
  await browser.close();
}
process.exit(failures.length ? 1 : 0);
