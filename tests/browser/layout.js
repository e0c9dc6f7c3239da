// What a reader sees of a minirotor report, measured in the rendered page (CSS pixels, page coordinates).
// Evaluated by tests/browser/test_reports_rendered.py; returns one JSON-ready object.
(() => {
  const root = document.documentElement;
  const box = (el) => {
    const r = el.getBoundingClientRect();
    return { left: r.left + scrollX, top: r.top + scrollY, right: r.right + scrollX, bottom: r.bottom + scrollY,
             width: r.width, height: r.height };
  };
  const visible = (el) => {  // drawn: not hidden, not folded away in a closed <details>
    const s = getComputedStyle(el);
    const folded = el.closest("details:not([open])");
    const shown = !folded || (el.tagName === "SUMMARY" && el.parentElement === folded) || el === folded;
    return shown && s.display !== "none" && s.visibility !== "hidden" && el.getClientRects().length > 0;
  };
  const lead = document.querySelector("[data-lead]");
  let overlaps = [];
  if (lead) {
    const a = box(lead);
    for (const el of document.body.querySelectorAll("*")) {
      if (el === lead || lead.contains(el) || el.contains(lead) || !visible(el)) continue;
      const b = box(el);
      if (b.width === 0 || b.height === 0) continue;
      const dx = Math.min(a.right, b.right) - Math.max(a.left, b.left);
      const dy = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
      if (dx > 0.5 && dy > 0.5) overlaps.push(`${el.tagName.toLowerCase()}.${el.className}#${el.id}`);
    }
  }
  // the first visible block after the title, in document order
  let first = null;
  const h1 = document.querySelector("h1");
  for (let el = h1 && h1.nextElementSibling; el; el = el.nextElementSibling) {
    if (el.tagName !== "STYLE" && el.tagName !== "SCRIPT" && visible(el)) { first = el; break; }
  }
  const leadText = lead ? (lead.querySelector("[data-headline]") || lead) : null;
  return {
    viewport: { width: root.clientWidth, height: innerHeight },
    page: { width: root.scrollWidth, height: root.scrollHeight, bodyWidth: document.body.scrollWidth },
    lead: lead && {
      box: box(lead), kind: lead.getAttribute("data-lead"), id: lead.id, className: lead.className,
      text: lead.innerText, headline: leadText && { box: box(leadText), text: leadText.innerText },
      border: getComputedStyle(lead).borderTopColor, firstAfterTitle: first === lead,
    },
    firstAfterTitle: first && `${first.tagName.toLowerCase()}.${first.className}#${first.id}`,
    overlaps,
    images: [...document.images].map((i) => ({
      alt: i.alt, complete: i.complete, natural: [i.naturalWidth, i.naturalHeight],
      textPx: i.dataset.textPx ? Number(i.dataset.textPx) : null,
      shown: [i.getBoundingClientRect().width, i.getBoundingClientRect().height], top: box(i).top,
      visible: visible(i),
    })),
    headings: [...document.querySelectorAll("h1, h2, h3, h4, h5, h6")].filter((h) => !h.closest("nav"))
      .map((h) => ({ level: Number(h.tagName[1]), id: h.id, text: h.textContent.trim(), top: box(h).top,
                     visible: visible(h) })),
    toc: [...document.querySelectorAll("nav a")].map((a) => ({ href: a.getAttribute("href"),
                                                                 text: a.textContent.trim() })),
    wide: [...document.body.querySelectorAll("*")].filter((el) => visible(el) && box(el).right > root.clientWidth + 0.5)
      .slice(0, 20).map((el) => `${el.tagName.toLowerCase()}.${el.className} right ${box(el).right.toFixed(0)}`),
    viewportMeta: !!document.querySelector('meta[name="viewport"]'),
    leads: document.querySelectorAll("[data-lead]").length,
    guidelinesOutsideLead: [...document.querySelectorAll(".guidelines, .failures, .passed")]
      .filter((el) => !(lead && lead.contains(el))).length,
    title: h1 && h1.textContent,
    scripts: document.scripts.length,
    links: [...document.querySelectorAll("a[href]")].map((a) => a.getAttribute("href")),
    text: document.body.innerText,
  };
})()
