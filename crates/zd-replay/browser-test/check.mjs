// Opens replay pages in headless Chromium (docs/replay.md, "Tested in a
// browser") and checks each: no console error or warning, no script run but
// the page's own (no dialog), no request but the page itself, a canvas
// that is not blank, the title shown as text, and the drawn tip at the
// first and last frame of every run where zd's forward kinematics puts it
// (for a Stewart platform, also each drawn leg's length against the leg
// input). Prints one JSON line per page; exits 1 when a check fails.
//
//   node check.mjs OUT_DIR PAGE.html [PAGE.html ...]
// (CHROMIUM: the browser, default /usr/bin/chromium; TIP_TOLERANCE in m.)
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';
import { basename, resolve } from 'node:path';

const [outDir, ...pages] = process.argv.slice(2);
const tolerance = Number(process.env.TIP_TOLERANCE || 1e-5);
const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
});
let failed = false;
for (const file of pages) {
    const url = pathToFileURL(resolve(file)).href;
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    const messages = [];
    const requests = [];
    let dialogs = 0;
    // The test's own read of the canvas's pixels makes the software GL warn
    // of a stall; every other warning or error counts.
    const ownRead = /GPU stall due to ReadPixels/;
    page.on('console', (m) => {
        if ((m.type() === 'error' || m.type() === 'warning') && !ownRead.test(m.text())) messages.push(`${m.type()}: ${m.text()}`);
    });
    page.on('pageerror', (e) => messages.push(`pageerror: ${e}`));
    page.on('request', (r) => { if (r.url() !== url) requests.push(r.url().slice(0, 80)); });
    page.on('dialog', (d) => { dialogs += 1; d.dismiss(); });
    const started = Date.now();
    await page.goto(url);
    try {
        await page.waitForFunction(() => window.zdReplay && window.zdReplay.ready, null, { timeout: 60000 });
    } catch (e) {
        failed = true;
        console.log(JSON.stringify({ page: basename(file), problems: [`never ready: ${messages.slice(0, 3).join(' | ') || e}`] }));
        await page.close();
        continue;
    }
    const loadMs = Date.now() - started;
    const result = await page.evaluate(() => {
        const data = JSON.parse(document.getElementById('zd-data').textContent);
        const worst = { tip: 0, leg: 0 };
        data.runs.forEach((run, i) => {
            for (const k of [0, run.t.length - 1]) {
                const tip = window.zdReplay.show(i, k);
                const p = run.p[k];
                worst.tip = Math.max(worst.tip, ...tip.map((v, j) => Math.abs(v - p[j])));
                if (window.zdReplay.legs) {
                    window.zdReplay.legs().forEach((l, j) => { worst.leg = Math.max(worst.leg, Math.abs(l - run.q[k][j])); });
                }
            }
        });
        window.zdReplay.show(0, 0);
        // The 3-D canvas's pixels that are not the background.
        const gl = document.querySelector('#view canvas');
        const c = document.createElement('canvas');
        c.width = gl.width; c.height = gl.height;
        const ctx = c.getContext('2d');
        ctx.drawImage(gl, 0, 0);
        const px = ctx.getImageData(0, 0, c.width, c.height).data;
        let drawn = 0;
        for (let k = 0; k < px.length; k += 4) {
            if (Math.abs(px[k] - 0xf4) + Math.abs(px[k + 1] - 0xf5) + Math.abs(px[k + 2] - 0xf7) > 24) drawn += 1;
        }
        return {
            runs: data.runs.length,
            frames: data.runs.map((r) => r.t.length),
            worst,
            drawn: drawn / (px.length / 4),
            titleShown: document.querySelector('h1').textContent === data.title && document.title === data.title,
            scripts: document.querySelectorAll('script').length,
            images: document.querySelectorAll('img').length,
            names: [...document.querySelectorAll('.bar .name')].map((e) => e.textContent),
            joints: data.robot.joints || null,
            meshes: window.zdReplay.meshes(),
            embedded: Object.keys(data.robot.meshes || {}).length,
            geometry: data.robot.geometry || null,
            options: [...document.querySelectorAll('select option')].map((o) => o.textContent),
            labels: data.runs.map((r) => r.label),
        };
    });
    await page.screenshot({ path: `${outDir}/${basename(file, '.html')}.png` });
    const problems = [];
    if (messages.length) problems.push(`console: ${messages.slice(0, 3).join(' | ')}`);
    if (requests.length) problems.push(`requests: ${requests.slice(0, 3).join(' ')}`);
    if (dialogs) problems.push(`${dialogs} dialogs (a script ran)`);
    if (!(result.worst.tip <= tolerance)) problems.push(`tip off by ${result.worst.tip} m`);
    if (!(result.worst.leg <= tolerance)) problems.push(`a leg off by ${result.worst.leg} m`);
    if (!(result.drawn > 0.02)) problems.push(`canvas nearly blank (${result.drawn})`);
    if (!result.titleShown) problems.push('title not shown as text');
    if (result.scripts !== 2 || result.images !== 0) problems.push(`${result.scripts} scripts and ${result.images} images in the page (2 and 0 made)`);
    if (result.joints && result.joints.join('\n') !== result.names.join('\n')) problems.push('a joint name not shown as text');
    if (result.embedded && (result.meshes.drawn === 0 || result.meshes.missing > 0)) problems.push(`meshes: ${JSON.stringify(result.meshes)} of ${result.embedded} embedded`);
    if (!result.labels.every((l) => result.options.includes(l))) problems.push('a run label not shown as text');
    failed ||= problems.length > 0;
    console.log(JSON.stringify({ page: basename(file), loadMs, ...result, problems }));
    await page.close();
}
await browser.close();
process.exit(failed ? 1 : 0);
